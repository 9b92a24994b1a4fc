"""Headings from outside may be wrapped: every law sees the same error.

A robot reports its yaw in (-pi, pi] (Bullet, an IMU, odometry, ROS), or
with any multiple of 2 pi, and so may a reference. The digital
controller wraps the heading error psi_e to (-pi, pi] before any law
reads it, so each controller must command exactly what it commands from
the continuous headings: the reference here is the same controller fed
the continuous headings, which is the behaviour asked for.

The robot is a perfect unicycle moved by the closed-form solution over
each sample (constant u, r), robot B the paper's circle in closed form;
both are independent of the package's models.
"""

import functools
import math

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.models.posture import (POSTURE_ERROR_LAYOUT, heading_error,
                                             posture_error_output, wrap_angle)

TS = 0.025                  # below place's and Kanayama's largest stable Ts
LAPS = 30.0                 # the paper circle: r_b = 0.5 rad/s, 12.6 s a lap
TWO_PI = 2 * np.pi
#: Every registered controller but 'mrac_saturation' (the paper's law
#: with a reference model that reads a realistic robot's wheel speeds,
#: which the digital controller does not receive).
CONTROLLERS = [name for name in twr.CONTROLLERS if name != "mrac_saturation"]


def unicycle_step(posture, u, r, h):
    """Move a unicycle exactly for h seconds at constant (u, r).

    psi(t) = psi0 + r t, so x(h) - x0 = (u/r)(sin(psi0 + r h) - sin psi0)
    = u h sinc(r h / 2) cos(psi0 + r h / 2), and likewise for y; the
    sinc form is also the straight line as r -> 0.
    """
    x, y, psi = posture
    half = 0.5 * r * h
    length = u * h * np.sinc(half / np.pi)      # np.sinc(z) = sin(pi z)/(pi z)
    return np.array([x + length * math.cos(psi + half),
                     y + length * math.sin(psi + half), psi + 2 * half])


def test_unicycle_step_is_the_exact_arc():
    # A quarter of a circle of radius 2 (u = 1, r = 0.5, h = pi) from the
    # origin heading 0 ends at (2, 2) heading pi/2; at r = 0 a straight
    # segment.
    np.testing.assert_allclose(unicycle_step((0.0, 0.0, 0.0), 1.0, 0.5, np.pi),
                               [2.0, 2.0, np.pi / 2], atol=1e-15)
    np.testing.assert_allclose(unicycle_step((1.0, 1.0, np.pi / 4), 2.0, 0.0,
                                             1.5),
                               [1 + 1.5 * np.sqrt(2), 1 + 1.5 * np.sqrt(2),
                                np.pi / 4], atol=1e-15)


def paper_reference(t, heading=lambda psi: psi):
    """Robot B of the paper at t: (x_b, y_b, psi_b, u_b, r_b)."""
    return (4.0 * math.sin(0.5 * t), 2.0 + 4.0 * (1.0 - math.cos(0.5 * t)),
            heading(0.5 * t), 2.0, 0.5)


def continuous_heading(psi):
    return psi


def stepping_run(source, measured=continuous_heading,
                 reference=continuous_heading, controller="mrac", horizon=LAPS):
    """Drive the unicycle with a TrackingController on the paper circle.

    Returns the commands, robot A's (continuous) path and the final state.
    """
    sc = twr.paper_scenario()
    ctrl = twr.TrackingController(source, TS, controller=controller)
    posture = np.array(sc.posture_a, dtype=float)
    n = round(horizon / TS)
    commands, path = np.empty((n, 2)), np.empty((n + 1, 3))
    path[0] = posture
    for k in range(n):
        t = k * TS
        seen = (posture[0], posture[1], measured(posture[2]))
        commands[k] = ctrl.step(t, seen, paper_reference(t, reference))
        posture = path[k + 1] = unicycle_step(posture, *commands[k], TS)
    return commands, path, ctrl.state


@functools.cache
def continuous_run(controller):
    return stepping_run(twr.paper_scenario(), controller=controller)


#: How the headings reach the controller: (measured, reference) maps of
#: the continuous headings.
VARIANTS = {
    "measured wrapped": (wrap_angle, continuous_heading),
    "measured wrapped + 6 pi, reference wrapped":
        (lambda psi: wrap_angle(psi) + 3 * TWO_PI, wrap_angle),
    "measured - 4 pi, reference + 2 pi":
        (lambda psi: psi - 2 * TWO_PI, lambda psi: psi + TWO_PI),
}


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_stepping_controller_ignores_how_headings_are_wrapped(controller,
                                                              variant):
    commands, path, state = continuous_run(controller)
    # several laps: robot A's heading passes pi and 3 pi (two wraps of
    # the measurement), the reference's too (0.5 t reaches 15 rad)
    assert path[:, 2].max() > 3 * np.pi and 0.5 * LAPS > 3 * np.pi
    measured, reference = VARIANTS[variant]
    wrapped = stepping_run(twr.paper_scenario(), measured, reference,
                           controller)
    np.testing.assert_allclose(wrapped[0], commands, rtol=0, atol=1e-9)
    np.testing.assert_allclose(wrapped[1], path, rtol=0, atol=1e-9)
    assert wrapped[2].keys() == state.keys()
    for name, z in state.items():   # gains, integrators, reference model
        np.testing.assert_allclose(wrapped[2][name], z, rtol=0, atol=1e-9)


def test_the_raw_heading_difference_breaks_on_wrapped_headings():
    # The same LQR with the unwrapped error (wrap=False): continuous
    # headings track the circle, wrapped ones lose it after half a turn.
    sc = twr.paper_scenario()
    raw = twr.sampled_loop(sc, TS, "lqr", wrap=False)
    _, path, _ = stepping_run(raw, controller="lqr")
    _, lost, _ = stepping_run(raw, wrap_angle, controller="lqr")
    target = np.array(paper_reference(LAPS)[:2])
    assert np.hypot(*(path[-1, :2] - target)) < 1e-6
    assert np.hypot(*(lost[-1, :2] - target)) > 0.5


def test_wrapping_is_bit_for_bit_silent_on_continuous_headings():
    # The paper's headings stay within 1.6 rad of each other: the wrapped
    # and the raw error are the same numbers, so are the commands.
    sc = twr.paper_scenario()
    wrapped = stepping_run(sc)
    raw = stepping_run(twr.sampled_loop(sc, TS, wrap=False))
    np.testing.assert_array_equal(wrapped[0], raw[0])
    np.testing.assert_array_equal(wrapped[1], raw[1])


@pytest.mark.parametrize("controller", ["mrac", "lqi"])
def test_stepping_controller_on_a_trajectory_reference(controller):
    # A Trajectory reports its heading wrapped (atan2); its continuous
    # version is np.unwrap of the samples (0.025 rad apart). A circle of
    # radius 1 m at 1 m/s: r_b = 1 rad/s, 1.3 laps in 8 s.
    path = twr.circle(radius=1.0, speed=1.0)
    sc = twr.trajectory_scenario(path, offset=(0.3, -0.2, 0.4), horizon=8.0)
    t = TS * np.arange(round(8.0 / TS))
    xb, yb, psi_wrapped = path.posture(t)
    psi_continuous = np.unwrap(psi_wrapped)
    assert np.ptp(psi_continuous) > 2 * np.pi > np.ptp(psi_wrapped) - 1e-9

    def run(reference_heading, measured):
        ctrl = twr.TrackingController(sc, TS, controller=controller)
        posture, commands = np.array(sc.posture_a, dtype=float), []
        for k, tk in enumerate(t):
            seen = (posture[0], posture[1], measured(posture[2]))
            ref = (xb[k], yb[k], reference_heading[k], 1.0, 1.0)
            commands.append(ctrl.step(tk, seen, ref))
            posture = unicycle_step(posture, *commands[-1], TS)
        return np.array(commands), posture

    continuous, end = run(psi_continuous, continuous_heading)
    wrapped, wrapped_end = run(psi_wrapped, wrap_angle)
    np.testing.assert_allclose(wrapped, continuous, rtol=0, atol=1e-9)
    np.testing.assert_allclose(wrapped_end, end, rtol=0, atol=1e-9)


# -- the sampled mode of mc.simulate with a robot reporting wrapped yaw

#: The paper scenario turned by pi - 0.5 about the origin: the same
#: motion (the posture error is invariant), but robot B's heading passes
#: pi at t = 1 s and robot A's starts beyond pi.
TURN = np.pi - 0.5


def turned(posture):
    x, y, psi = posture
    c, s = math.cos(TURN), math.sin(TURN)
    return (c * x - s * y, s * x + c * y, psi + TURN)


def reporting_wrapped_yaw(plant, offset):
    """The plant, its outputs psi_a and psi_b wrapped (psi_a + offset)."""
    labels = list(plant.output_labels)
    i_a, i_b = labels.index("psi_a"), labels.index("psi_b")

    def output(t, x, u, params):
        y = np.array(plant.output(t, x, u), dtype=float)
        y[i_a] = wrap_angle(y[i_a]) + offset
        y[i_b] = wrap_angle(y[i_b])
        return y

    return ct.nlsys(lambda t, x, u, params: plant.dynamics(t, x, u), output,
                    inputs=plant.input_labels, outputs=labels,
                    states=plant.state_labels, name=plant.name)


def sampled_run(loop, plant, scenario, horizon):
    nref = loop.controller.ninputs - 8
    U = np.array([scenario.u_b, scenario.r_b, *scenario.r[:nref]])
    return mc.simulate(mc.sampled_system(plant, loop.controller,
                                         sample_time=TS),
                       np.linspace(0.0, horizon, int(round(horizon / TS)) + 1), U,
                       {"plant": loop.X0, "controller": loop.Z0},
                       rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_sampled_loop_ignores_a_robot_reporting_wrapped_yaw(controller):
    sc = twr.paper_scenario().replace(posture_a=turned((0.2, 3.0, np.pi / 2)),
                                      posture_b=turned((0.0, 2.0, 0.0)))
    T = 2.0                                  # psi_b's report jumps at 1 s
    loop = twr.sampled_loop(sc, TS, controller)
    continuous = sampled_run(loop, loop.plant, sc, T)
    psi_b = continuous.outputs[list(continuous.output_labels).index("psi_b")]
    assert psi_b[0] < np.pi < psi_b[-1]       # its report jumps by -2 pi
    wrapped = sampled_run(loop, reporting_wrapped_yaw(loop.plant, -TWO_PI),
                          sc, T)
    np.testing.assert_allclose(wrapped.samples.outputs,
                               continuous.samples.outputs, rtol=0, atol=1e-9)
    # plant and controller states: robots, gains, integrators
    np.testing.assert_allclose(wrapped.states, continuous.states, rtol=0,
                               atol=1e-9)


# -- the posture-error block itself

def test_heading_error_is_exact_inside_and_wraps_outside(rng):
    inside = rng.uniform(-np.pi, np.pi, 200)
    assert all(heading_error(d) == d for d in inside)     # bit for bit
    assert heading_error(np.pi) == np.pi
    assert heading_error(-np.pi) == np.pi                 # (-pi, pi]
    # hand values: 3 pi / 2 -> -pi / 2, -7 -> 2 pi - 7, 100 -> 100 - 32 pi
    for d, expected in [(1.5 * np.pi, -0.5 * np.pi), (-7.0, TWO_PI - 7.0),
                        (100.0, 100.0 - 32 * np.pi), (5.0, 5.0 - TWO_PI)]:
        assert heading_error(d) == pytest.approx(expected, abs=1e-13)
    for d in rng.uniform(-60.0, 60.0, 200):
        w = heading_error(d)
        assert -np.pi < w <= np.pi
        assert math.remainder(d - w, TWO_PI) == pytest.approx(0.0, abs=1e-12)


def test_posture_error_block_reads_any_multiple_of_two_pi(rng):
    block = twr.posture_error(wrap=True)
    for _ in range(20):
        pa, pb = rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3)
        pb[2] = pa[2] + rng.uniform(-3.1, 3.1)      # less than pi apart
        expected = block.output(0, [], np.concatenate([pa, pb]))
        np.testing.assert_allclose(expected[2], pb[2] - pa[2], atol=1e-15)
        ka, kb = rng.integers(-5, 6, 2)
        shifted = np.concatenate([pa + [0, 0, ka * TWO_PI],
                                  pb + [0, 0, kb * TWO_PI]])
        np.testing.assert_allclose(block.output(0, [], shifted), expected,
                                   rtol=0, atol=1e-13)


def test_compiled_posture_error_wraps_like_python():
    numba = pytest.importorskip("numba")
    from mrac_control.kernel.jit import register_jitables
    register_jitables()     # the package's equations, as a compile does

    @numba.njit
    def compiled(u, theta):
        y = np.zeros(3)
        posture_error_output(0.0, np.zeros(0), u, theta, y)
        return y

    for u in ([0.1, 0.2, -3.0, 1.0, -0.5, 3.0],
              [0.1, 0.2, 0.3, 1.0, -0.5, 1.2],
              [0.0, 0.0, np.pi, 0.0, 0.0, 0.0]):
        u = np.array(u)
        for wrap in (False, True):
            theta = POSTURE_ERROR_LAYOUT.pack(wrap=wrap)
            y = np.zeros(3)
            posture_error_output(0.0, np.zeros(0), u, theta, y)
            np.testing.assert_array_equal(compiled(u, theta), y)
    assert compiled(np.array([0, 0, -3.0, 0, 0, 3.0]),
                    POSTURE_ERROR_LAYOUT.pack(wrap=True))[2] == \
        pytest.approx(6.0 - TWO_PI)


def test_wrap_must_be_a_bool():
    with pytest.raises(TypeError, match="^wrap: expected a bool"):
        twr.sampled_loop(twr.paper_scenario(), TS, wrap=1)
