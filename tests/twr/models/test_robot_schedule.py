"""Robot A whose ground changes in time: slip, wheel radii, heading bias.

Each change must happen at its stated time (checked on the block's
output around the time and on closed-form open-loop paths), the fast
paths must run the same equations, and bad schedules must be refused
with a message naming ``schedule``.
"""

import warnings

import control as ct
import numpy as np
import pytest

from mrac_control import twr
from mrac_control.engine.codegen import LoopCode
from _compiled import assert_step_matches
from mrac_control.twr.models.schedule import SCHEDULED, check_schedule

TIGHT = {"rtol": 1e-10, "atol": 1e-12}
SCHEDULE = ((2.0, {"slip": 0.5}), (3.0, {"heading_bias": 0.1}),
            (3.5, {"radius_error": (1.1, 0.9), "slip": 1.0}))


def open_loop(options, horizon, u_a=1.0, r_a=0.0):
    robot = twr.realistic_robot(options)
    t = np.linspace(0.0, horizon, 201)
    U = np.vstack([np.full_like(t, u_a), np.full_like(t, r_a)])
    return ct.input_output_response(robot, t, U, [0.0, 0.0, 0.0],
                                    solve_ivp_kwargs=TIGHT)


def true_velocity(robot, t, u=(1.0, 0.0)):
    y = robot.output(t, np.zeros(3), np.array(u), robot.params)
    labels = list(robot.output_labels)
    return y[labels.index("u_a_true")], y[labels.index("r_a_true")]


def test_every_change_happens_at_its_time():
    robot = twr.realistic_robot(twr.RobotOptions(schedule=SCHEDULE))
    # Commanded (1 m/s, 0): before and at each change, by hand.
    # rho = (1.1, 0.9), b = 0.4: u_g = 1, r_g = (1.1 - 0.9) / 0.4 = 0.5.
    expected = [(2.0, (1.0, 0.0), (0.5, 0.0)),
                (3.0, (0.5, 0.0), (0.5, 0.1)),
                (3.5, (0.5, 0.1), (1.0, 0.6))]
    for t_c, before, after in expected:
        np.testing.assert_allclose(true_velocity(robot, t_c - 1e-9), before,
                                   atol=1e-12)
        np.testing.assert_allclose(true_velocity(robot, t_c), after,
                                   atol=1e-12)


def test_open_loop_path_matches_the_closed_form():
    # 0-2 s at 1 m/s, 2-3 s at 0.5 m/s: x = 2.5; 3-4 s turning at 0.1
    # rad/s at 0.5 m/s: an arc of radius 5.
    response = open_loop(twr.RobotOptions(schedule=SCHEDULE[:2]), horizon=4.0)
    want = [2.5 + 0.5 * np.sin(0.1) / 0.1, 0.5 * (1 - np.cos(0.1)) / 0.1, 0.1]
    np.testing.assert_allclose(response.states[:, -1], want, rtol=1e-8)


def test_unequal_wheel_radii_turn_a_straight_command():
    # rho = (1.1, 0.9), b = 0.4: u = 1 m/s, r = 0.5 rad/s, a circle of
    # radius 2 m; at t = 2 s the heading is 1 rad.
    response = open_loop(twr.RobotOptions(radius_error=(1.1, 0.9)), horizon=2.0)
    want = [2.0 * np.sin(1.0), 2.0 * (1 - np.cos(1.0)), 1.0]
    np.testing.assert_allclose(response.states[:, -1], want, rtol=1e-8)


def test_generated_rhs_reads_the_schedule(rng):
    sc = twr.paper_scenario().replace(robot=twr.RobotOptions(
        schedule=SCHEDULE, time_constant=0.2, max_wheel_speed=30.0))
    loop, _ = twr.build_loop(sc, "lqi")
    code = LoopCode(loop)
    theta = code.theta({}, 50.0)
    module = code.module(False)
    for t in (1.0, 2.0, 2.5, 3.2, 3.5, 8.0):
        z = rng.normal(size=loop.nstates)
        u = np.array([2.0, 0.5])
        assert_step_matches(module, theta, loop, t, z, u)


def test_bias_weight_follows_a_mid_run_slip_step():
    # No slip until 10 s: the ideal bias weight is 0; slip 0.5 after:
    # W = (u_b (1/0.5 - 1), r_b (1/0.5 - 1)) = (2, 0.5).
    sc = twr.paper_scenario().replace(robot=twr.RobotOptions(
        schedule=((10.0, {"slip": 0.5}),)))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Unused output", UserWarning)
        response = twr.simulate(sc, horizon=30.0, controller="mrac_matched_bias",
                                rtol=1e-9, atol=1e-12)
    labels = list(response.state_labels)
    W = np.array([response.states[labels.index(f"mrac_W[0,{j}]")]
                  for j in range(2)])
    before = np.searchsorted(response.time, 10.0)
    np.testing.assert_allclose(W[:, before - 1], 0.0, atol=1e-4)
    np.testing.assert_allclose(W[:, -1], [2.0, 0.5], rtol=1e-4)


@pytest.mark.parametrize("schedule, match", [
    (((2.0, {"slip": 0.5}), (1.0, {"slip": 1.0})), r"^schedule\[1\]"),
    (((2.0, {"slip": 0.5}), (2.0, {"slip": 1.0})), r"^schedule\[1\]"),
    (((0.0, {"slip": 0.5}),), r"^schedule\[0\]"),
    (((1.0, {"mass": 2.0}),), r"^schedule\[0\]"),
    (((1.0, {"slip": -1.0}),), r"^schedule\[0\]\['slip'\]"),
    (((1.0, {"heading_bias": np.inf}),), r"^schedule\[0\]\['heading_bias'\]"),
])
def test_bad_schedules_name_the_argument(schedule, match):
    with pytest.raises(ValueError, match=match):
        twr.RobotOptions(schedule=schedule)


@pytest.mark.parametrize("field, value", [
    ("radius_error", 0.0), ("radius_error", (1.0, -0.5)),
    ("heading_bias", "fast")])
def test_bad_ground_effects_name_the_field(field, value):
    with pytest.raises(ValueError, match=f"^{field}"):
        twr.RobotOptions(**{field: value})


def test_schedule_type_errors_name_the_argument():
    with pytest.raises(TypeError, match=r"^schedule"):
        twr.RobotOptions(schedule="wet floor")
    with pytest.raises(TypeError, match=r"^schedule\[0\]"):
        twr.RobotOptions(schedule=(1.0,))


# ----------------------------------------------------------------------
# Robot schedules: the checked form, and each refusal at its boundary.

def test_checked_form_sorted_pairs_and_scalar_effects():
    out = check_schedule([(1.0, {"slip": 0.8, "heading_bias": 0.1}),
                          (2.5, [("radius_error", (1.1, 0.9))])])
    assert out == ((1.0, (("heading_bias", 0.1), ("slip", (0.8, 0.8)))),
                   (2.5, (("radius_error", (1.1, 0.9)),)))
    assert check_schedule(None) == ()
    assert SCHEDULED == ("slip", "radius_error", "heading_bias")


@pytest.mark.parametrize("schedule, exc, message", [
    ({"slip": 1.0}, TypeError, r"^schedule: expected a sequence"),
    ("slip", TypeError, r"^schedule: expected a sequence"),
    ([(1.0,)], TypeError, r"^schedule\[0\]: expected a \(time, dict\) pair"),
    ([(1.0, 2.0)], TypeError, r"^schedule\[0\]: expected a \(time, dict\) pair"),
    ([(0.0, {"slip": 1.0})], ValueError, r"^schedule\[0\]: must be > 0"),
    ([(1.0, {"slip": 1.0}), (1.0, {"slip": 0.9})], ValueError,
     r"^schedule\[1\]: times must increase strictly"),
    ([(1.0, {})], ValueError, r"^schedule\[0\]: expected changes of"),
    ([(1.0, {"grip": 1.0})], ValueError, r"^schedule\[0\]: expected changes of"),
    ([(1.0, {"heading_bias": True})], ValueError,
     r"^schedule\[0\]\['heading_bias'\]: expected a finite number"),
    ([(1.0, {"heading_bias": float("nan")})], ValueError,
     r"^schedule\[0\]\['heading_bias'\]: expected a finite number"),
    ([(1.0, {"slip": (1.0, 0.0)})], ValueError,
     r"^schedule\[0\]\['slip'\]: entries must be > 0"),
])
def test_refusals_name_the_entry(schedule, exc, message):
    with pytest.raises(exc, match=message):
        check_schedule(schedule)
