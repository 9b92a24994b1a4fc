"""The fused and batch paths run the loop `twr.simulate` runs.

Their right-hand side is generated from the blocks' own equations, so it
must equal the interconnected loop's at any state, for every controller,
modification, feature and robot option; and their responses must equal
`twr.simulate`'s (integrated tightly) to solver tolerance.
"""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import DivergenceError, twr
from mrac_control.engine.codegen import LoopCode
from mrac_control.twr.scenarios import circle_reversed_scenario, line_scenario

T = 4.0
TIGHT = {"rtol": 1e-10, "atol": 1e-12}
ROBOT = twr.RobotOptions(max_wheel_speed=25.0, saturation="scale",
                         time_constant=(0.2, 0.1), slip=(0.9, 0.8),
                         noise_std=(0.02, 0.02, 0.01), noise_spacing=0.1,
                         noise_seed=3)


def general_scenario():
    """A scenario that exercises every parameter of the MRAC law."""
    return twr.paper_scenario().replace(
        name="general", posture_a=(-1.0, 0.5, -2.0), u_b=1.2, r_b=-0.4,
        Am=np.array([[-3.0, 1.0, 0.0], [0.0, -2.0, 0.5], [0.0, 0.0, -8.0]]),
        Bm=np.array([[1.0, 0.0], [0.5, 1.0], [0.0, 2.0]]),
        K2_0=np.array([[0.5, 0.0], [0.0, 0.2]]), r=np.array([0.3, -0.2]),
        xm0=np.array([0.1, -0.1, 0.05]),
        gamma_x=np.array([[2.0, 0.3, 0.0], [0.3, 1.0, 0.0], [0.0, 0.0, 0.5]]),
        gamma_r=0.7, Q=np.diag([50.0, 5.0, 2.0]))


PAPER = twr.paper_scenario()
EIGHT = twr.trajectory_scenario(twr.figure_eight(), offset=(0.3, -0.2, 0.2),
                                horizon=T)
#: name -> (scenario, controller): every controller, every modification,
#: features, every robot option alone and together, trajectories.
CASES = {
    "paper-mrac": (PAPER, "mrac"),
    "general-mrac": (general_scenario(), "mrac"),
    "line-lqr": (line_scenario(), "lqr"),
    "reversed-place": (circle_reversed_scenario(), "place"),
    "paper-kanayama": (PAPER, "kanayama"),
    "sigma": (PAPER.replace(law_options={"modification": mc.sigma_modification(0.3)}), "mrac"),
    "e-mod": (PAPER.replace(law_options={"modification": mc.e_modification(0.5)}),
              "mrac"),
    "projection": (PAPER.replace(law_options={"modification": mc.projection(2.0)}), "mrac"),
    "deadzone": (PAPER.replace(law_options={"modification": mc.dead_zone(0.3)}), "mrac"),
    "bias": (PAPER.replace(law_options={"features": "bias", "gamma_w": 2.0},
                           robot=twr.RobotOptions(slip=0.7)), "mrac"),
    "transpose-adapt": (PAPER.replace(law_options={"law_form": "transpose",
                                                   "features": "states"}),
                        "mrac"),
    "clip": (PAPER.replace(robot=twr.RobotOptions(max_wheel_speed=20.0)),
             "mrac"),
    "scale": (PAPER.replace(robot=twr.RobotOptions(max_wheel_speed=20.0,
                                                   saturation="scale")),
              "lqr"),
    "lag": (PAPER.replace(robot=twr.RobotOptions(time_constant=0.2)), "mrac"),
    "slip": (PAPER.replace(robot=twr.RobotOptions(slip=(0.6, 1.2))),
             "kanayama"),
    "noise-hold": (PAPER.replace(robot=twr.RobotOptions(
        noise_std=0.01, noise_interpolation="hold")), "mrac"),
    "noise-linear": (PAPER.replace(robot=twr.RobotOptions(
        noise_std=0.01, noise_interpolation="linear")), "lqr"),
    "everything": (EIGHT.replace(robot=ROBOT), "mrac"),
    "everything-kanayama": (EIGHT.replace(robot=ROBOT), "kanayama"),
    "waypoints": (twr.trajectory_scenario(
        twr.waypoint_path([(0, 0), (3, 1), (6, 0), (9, 2)], speed=1.5),
        offset=(0.0, 0.4, 0.1), horizon=T), "place"),
}


@pytest.fixture(scope="module")
def references():
    return {name: twr.simulate(sc, horizon=T, controller=ctl, **TIGHT)
            for name, (sc, ctl) in CASES.items()}


def assert_close(actual, desired, rtol):
    """Each row within rtol of the row's largest magnitude."""
    actual, desired = np.asarray(actual), np.asarray(desired)
    scale = np.maximum(np.abs(desired).max(axis=-1, keepdims=True), 1e-12)
    np.testing.assert_array_less(np.abs(actual - desired) / scale, rtol)


@pytest.mark.parametrize("name", CASES)
def test_generated_rhs_equals_the_loop_at_random_states(name, rng):
    sc, controller = CASES[name]
    loop, _ = twr.build_loop(sc, controller)
    code = LoopCode(loop)
    theta = code.theta({}, 50.0)
    modules = [code.module(False)]
    if code.jit:
        modules.append(code.module(True))
    for _ in range(3):
        z = rng.normal(size=loop.nstates)
        u = np.concatenate([rng.uniform(0.5, 3, 1), rng.uniform(-1, 1, 1),
                            rng.normal(size=loop.ninputs - 2)])
        t = rng.uniform(0, 20)
        want_dz, want_y = loop._rhs(t, z, u), loop._out(t, z, u)
        for module in modules:
            dz, y = np.zeros(loop.nstates), np.zeros(loop.noutputs)
            sig = np.zeros(module.NSIG)
            module.rhs(t, z, u, theta, dz, sig)
            module.out_fn(t, z, u, theta, y, sig)
            np.testing.assert_allclose(dz, want_dz, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(y, want_y, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", CASES)
def test_fused_response_agrees_with_the_loop(name, references):
    sc, controller = CASES[name]
    ref = references[name]
    got = twr.batch.simulate_fused(sc, horizon=T, controller=controller, **TIGHT)
    assert list(got.output_labels) == list(ref.output_labels)
    assert list(got.state_labels) == list(ref.state_labels)
    np.testing.assert_array_equal(got.time, ref.time)
    assert_close(got.outputs, ref.outputs, 1e-6)
    assert_close(got.states, ref.states, 1e-6)


def test_fused_drivers_agree():
    sc, controller = CASES["everything"]
    direct = twr.batch.simulate_fused(sc, horizon=2.0, **TIGHT)
    reference = twr.batch.simulate_fused(sc, horizon=2.0, engine="python", **TIGHT)
    assert_close(direct.outputs, reference.outputs, 1e-8)
    assert_close(direct.states, reference.states, 1e-8)


#: Error model of the batch-against-loop comparison.
#:
#: Both paths run the same Dormand-Prince 5(4) pair with the same initial
#: step, error norm and step-size controller, so at the *same* tolerances
#: (TIGHT) they take the same steps wherever the right-hand side is smooth,
#: and differ by round-off only: SMOOTH_ROUNDOFF (measured at most 5e-13,
#: margin 2000x). The cases below have a kink or a jump in the right-hand
#: side (wheel saturation, projection, interpolated or held noise, the
#: corners of a waypoint path). At a kink the embedded error estimate is
#: dominated by the kink, so a round-off difference (FMA or vector code on
#: the host CPU) can flip one step's acceptance. From then on the two runs
#: are two valid integrations at rtol 1e-10 and differ by up to their
#: global errors, which rtol does not bound there. Measured against the
#: batch at rtol 1e-12 (atol 1e-14), the global error at TIGHT is at most
#: 1.4e-6 for 'clip' (the wheel clipped on a long stretch) and 1.5e-7 for
#: the others ('noise-linear'); the batch and the loop differ by at most
#: 5.9e-7 ('clip') and 1.7e-7 ('noise-linear'). Each tolerance is at least
#: twice the larger run's global error (2 x 1.4e-6 -> 3e-6, 2 x 1.5e-7 ->
#: 1e-6), and the measured differences sit 5x ('clip') and 6x (the others)
#: below it. `python benchmarks/agreement_error.py` prints these figures.
#:
#: The test used to integrate the batch at its default rtol (1e-9) against
#: loops integrated at 1e-10, so it measured the batch's own global error
#: at 1e-9, which on 'scale' and 'noise-linear' is 2e-6 relative; whether
#: it crossed the old 1e-6 depended on those round-off decisions.
SMOOTH_ROUNDOFF = 1e-12
NONSMOOTH = {"clip": 3e-6, "scale": 1e-6, "projection": 1e-6,
             "noise-hold": 1e-6, "noise-linear": 1e-6, "everything": 1e-6,
             "everything-kanayama": 1e-6, "waypoints": 1e-6}


def test_batch_agrees_with_the_loop(references):
    """One batch of every case at the loop's tolerances: see NONSMOOTH."""
    names = list(CASES)
    batch = twr.batch.simulate_batch([CASES[n][0] for n in names], horizon=T,
                                controller=[CASES[n][1] for n in names],
                                **TIGHT)
    for i, name in enumerate(names):
        ref = references[name]
        labels = list(ref.state_labels)
        ax = "x_a_true" if "x_a_true" in ref.output_labels else "x_a"
        ay = ax.replace("x_a", "y_a")
        final = np.hypot(ref.outputs["x_b"][-1] - ref.outputs[ax][-1],
                         ref.outputs["y_b"][-1] - ref.outputs[ay][-1])
        tol = NONSMOOTH.get(name, SMOOTH_ROUNDOFF)
        assert abs(batch.final_position_error[i] - final) < tol, name
        got = batch.response(i)
        assert list(got.state_labels) == labels
        gains = [k for k, label in enumerate(labels) if "mrac_" in label]
        final_gains = ref.states[gains, -1]
        scale = max(np.abs(final_gains).max(initial=0.0), 1.0)
        np.testing.assert_allclose(got.states[gains, -1], final_gains,
                                   rtol=0, atol=tol * scale, err_msg=name)
        np.testing.assert_allclose(got.inputs, ref.inputs, rtol=1e-14)
        assert_close(got.outputs, ref.outputs, tol)


def test_batch_default_tolerance_error_is_the_integrators():
    """At its default rtol the batch is within the loop's own spread.

    On a smooth case the global error of an adaptive Runge-Kutta run is
    proportional to rtol (tolerance proportionality), so the batch at its
    default rtol (1e-9) differs from the loop at 1e-10 by about 10x the
    loop's own spread between rtol 1e-10 and 1e-11, and far less than
    the 1e-6 promised to users.
    """
    sc, controller = CASES["e-mod"]
    tight = twr.simulate(sc, horizon=T, controller=controller, **TIGHT)
    tighter = twr.simulate(sc, horizon=T, controller=controller, rtol=1e-11,
                           atol=1e-13)
    default = twr.batch.simulate_batch(sc, horizon=T, controller=controller).response(0)
    scale = np.abs(tight.outputs).max(axis=-1, keepdims=True)
    spread = (np.abs(tight.outputs - tighter.outputs) / scale).max()
    error = (np.abs(default.outputs - tight.outputs) / scale).max()
    assert 1e-12 < spread < 1e-8
    assert error < 100 * spread and error < 1e-6


def test_python_engine_agrees_with_the_loop(references):
    names = ["general-mrac", "everything"]
    batch = twr.batch.simulate_batch([CASES[n][0] for n in names], horizon=T,
                                controller=[CASES[n][1] for n in names],
                                engine="generated")
    assert batch.engine == ["generated", "generated"]
    for i, name in enumerate(names):
        assert_close(batch.response(i).states, references[name].states, 1e-6)


def test_noise_is_the_same_on_every_path():
    """The measured minus the true posture is the seed's NoiseSignal."""
    sc = PAPER.replace(robot=twr.RobotOptions(noise_std=(0.03, 0.02, 0.01),
                                              noise_seed=11))
    noise = sc.robot.noise()
    for response in (twr.simulate(sc, horizon=2.0),
                     twr.batch.simulate_fused(sc, horizon=2.0),
                     twr.batch.simulate_batch(sc, horizon=2.0).response(0)):
        o = response.outputs
        measured = np.array([o["x_a"] - o["x_a_true"], o["y_a"] - o["y_a_true"],
                             o["psi_a"] - o["psi_a_true"]])
        np.testing.assert_allclose(measured, noise(response.time), atol=1e-12)


def test_runs_differing_in_seed_share_a_loop_but_not_the_noise():
    base = PAPER.replace(robot=twr.RobotOptions(noise_std=0.02))
    runs = [base.replace(robot=base.robot.replace(noise_seed=s))
            for s in (1, 2, 1)]
    batch = twr.batch.simulate_batch(runs, horizon=2.0)
    assert len(batch.groups) == 1
    x = batch.signal("x_a")
    assert np.array_equal(x[0], x[2]) and not np.allclose(x[0], x[1])
    alone = twr.simulate(runs[1], horizon=2.0, **TIGHT)
    np.testing.assert_allclose(x[1], alone.outputs["x_a"], atol=1e-6)


def test_params_vary_a_block_without_rebuilding(references):
    """python-control's params reach the generated code (slip here)."""
    sc, controller = CASES["slip"]
    loop, x0 = twr.build_loop(sc, controller)
    code = LoopCode(loop)
    theta = code.theta({"slip": (1.0, 1.0)}, 10.0)
    plain_loop, _ = twr.build_loop(sc.replace(robot=twr.RobotOptions()),
                                   controller)
    z, u = x0 + 0.1, np.array([2.0, 0.5])
    dz, sig = np.zeros(loop.nstates), np.zeros(code.module(False).NSIG)
    code.module(False).rhs(0.0, z, u, theta, dz, sig)
    np.testing.assert_allclose(dz, plain_loop._rhs(0.0, z, u), atol=1e-12)


def test_divergence_has_the_semantics_of_twr_simulate():
    sc = PAPER.replace(gamma_x=3.0)   # K1[0,0] passes 3 within 10 s
    ref = twr.simulate(sc, horizon=10.0, guards=mc.Guards(gain_bound=3.0,
                                                     on_divergence="flag"))
    assert ref.diverged
    flag = mc.Guards(gain_bound=3.0, on_divergence="flag")
    fused = twr.batch.simulate_fused(sc, horizon=10.0, guards=flag)
    slow = PAPER.replace(gamma_x=0.2, gamma_r=0.2)     # stays under 3
    batch = twr.batch.simulate_batch([sc, slow], horizon=10.0, guards=flag)
    assert fused.diverged and fused.divergence.signal == ref.divergence.signal
    assert list(batch.diverged) == [True, False]
    error = batch.divergence(0)
    assert error.signal == ref.divergence.signal
    assert abs(error.time - ref.divergence.time) < 0.05
    assert batch.response(0).time[-1] <= error.time
    with pytest.raises(DivergenceError, match="run 0 diverged"):
        twr.batch.simulate_batch([sc, slow], horizon=10.0,
                                 guards=mc.Guards(gain_bound=3.0))


def test_step_budget_ends_a_stiff_run():
    sc = PAPER.replace(gamma_x=1e9)
    stops = []
    for engine in ("compiled_dopri", "generated"):
        batch = twr.batch.simulate_batch(
            sc, horizon=5.0, engine=engine, velocity_bound=None,
            guards=mc.Guards(max_steps=3000, on_divergence="flag",
                             gain_bound=None))
        error = batch.divergence(0)
        # 3000 accepted steps, six evaluations each, and the rejected ones
        assert batch.status[0] == 3 and batch.nfev[0] > 6 * 3000
        assert error.reason == "steps" and "3000 solver steps" in str(error)
        stops.append((error.signal, error.time))
    # the two integrators take the same steps up to round-off, which the
    # stiff loop amplifies a little
    assert stops[0][0] == stops[1][0]
    assert stops[0][1] == pytest.approx(stops[1][1], rel=1e-3)
    # and by default (twr.simulate's budget and gain bound) it stops too
    default = twr.batch.simulate_batch(
        sc, horizon=5.0, guards=mc.Guards(on_divergence="flag"))
    assert default.diverged[0]
