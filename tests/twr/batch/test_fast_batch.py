"""The batch integrator and the batch API.

Agreement with the interconnected loop is in test_fast_agreement.py;
here: each engine is scipy's RK45 run by run, runs do not see each
other, the Python engine works without numba, bad input is refused.
"""

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import mrac_control as mc
from mrac_control import twr
from mrac_control.engine.codegen import LoopCode
from mrac_control.kernel.jit import numba_available

ENGINES = ["generated", pytest.param("compiled_dopri", marks=pytest.mark.skipif(
    not numba_available(), reason="numba is not installed"))]
PAPER = twr.paper_scenario()


def scipy_rk45(scenario, controller, timepts, rtol, atol):
    """solve_ivp's RK45 on the interconnected loop's own right-hand side."""
    loop, x0 = twr.build_loop(scenario, controller)
    u = np.array([scenario.u_b, scenario.r_b, *scenario.r][:loop.ninputs])
    return solve_ivp(lambda t, z: loop._rhs(t, z, u), (timepts[0], timepts[-1]),
                     x0, t_eval=timepts, method="RK45", rtol=rtol, atol=atol)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("controller", ["mrac", "kanayama"])
def test_each_run_is_scipy_rk45(engine, controller):
    sc = PAPER.replace(posture_a=(0.5, 1.0, 2.0))
    timepts = twr.time_points(sc, 3.0)
    for rtol, atol in ((1e-6, 1e-9), (1e-9, 1e-11)):
        want = scipy_rk45(sc, controller, timepts, rtol, atol)
        batch = twr.batch.simulate_batch(sc, horizon=3.0, controller=controller,
                                    rtol=rtol, atol=atol, engine=engine)
        assert batch.nfev[0] == want.nfev
        np.testing.assert_allclose(batch.states[0], want.y, rtol=1e-9,
                                   atol=1e-11)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_run_does_not_depend_on_the_other_runs(engine):
    runs = [PAPER.replace(posture_a=(x, 3.0, psi))
            for x, psi in ((0.2, 1.5), (-2.0, -1.0), (1.0, 3.0))]
    alone = twr.batch.simulate_batch(runs[1], horizon=2.0, engine=engine)
    together = twr.batch.simulate_batch(runs, horizon=2.0, engine=engine)
    np.testing.assert_allclose(together.states[1], alone.states[0],
                               rtol=1e-13, atol=1e-13)
    assert together.nfev[1] == alone.nfev[0]
    assert len(set(together.nfev)) > 1          # the runs had their own steps
    assert len(together.groups) == 1            # one loop for the three


def test_python_engine_works_without_numba(monkeypatch):
    """The fallback for machines without numba: same answer, no compiler."""
    from mrac_control.kernel import jit as _jit
    from mrac_control.engine import codegen as _codegen
    monkeypatch.setattr(_jit, "NUMBA", False)
    monkeypatch.setattr(_codegen, "NUMBA", False)
    # loops built by earlier tests (with numba) are not this machine's
    from mrac_control.twr.batch import _runs
    monkeypatch.setattr(_runs, "_BUILT", type(_runs._BUILT)())
    batch = twr.batch.simulate_batch(PAPER, horizon=1.0)
    assert batch.engine == ["generated"]
    for engine in ("compiled_dopri", "compiled"):
        with pytest.raises(ImportError, match=f"^engine: '{engine}' needs "
                                              f"numba"):
            twr.batch.simulate_batch(PAPER, horizon=1.0, engine=engine)
    with pytest.raises(ImportError, match="^engine: 'compiled' needs numba"):
        twr.batch.fused_loop(PAPER, engine="compiled")
    fused = twr.batch.simulate_fused(PAPER, horizon=1.0)
    np.testing.assert_allclose(fused.states[:, -1],
                               twr.simulate(PAPER, horizon=1.0).states[:, -1],
                               rtol=1e-9)


def test_a_user_block_runs_on_the_python_engine():
    """A controller that is no kernel is not refused: it runs in Python."""
    K = twr.lqr_law(2.0, 0.5).params["K"]
    block = ct.nlsys(None, lambda t, x, u, p: -K @ u, inputs=["x_e", "y_e",
                                                                 "psi_e"],
                     outputs=["u[0]", "u[1]"], name="mine")
    batch = twr.batch.simulate_batch(PAPER, horizon=2.0, controller=block)
    assert batch.engine == ["generated"]
    ref = twr.batch.simulate_batch(PAPER, horizon=2.0, controller="lqr")
    np.testing.assert_allclose(batch.states, ref.states, rtol=1e-9,
                               atol=1e-12)


@pytest.mark.parametrize("engine", ENGINES)
def test_non_finite_state_is_flagged_not_nan(engine):
    runs = [PAPER, PAPER.replace(u_b=1e308)]
    # a command of 1e308 is refused at t = 0, as by twr.simulate
    with pytest.raises(ValueError, match=r"^velocity_bound: scenarios\[1\]"):
        twr.batch.simulate_batch(runs, horizon=2.0, engine=engine)
    with np.errstate(all="ignore"):
        batch = twr.batch.simulate_batch(runs, horizon=2.0, engine=engine,
                                    guards=mc.Guards(on_divergence="flag"),
                                    velocity_bound=None)
        assert list(batch.diverged) == [False, True]
        assert batch.status[1] == 1
        error = batch.divergence(1)
        assert error.reason == "solver" and error.time == 0.0
        assert "the solver stopped" in str(error)
        # the largest state at t = 0: robot A's y_a = 3 (the paper's start)
        assert error.signal == "robot_a_y_a"
        with pytest.raises(RuntimeError, match="^run 1 diverged"):
            twr.batch.simulate_batch(runs, horizon=2.0, engine=engine,
                                     velocity_bound=None)


def test_batch_response_accessors():
    runs = [PAPER, twr.get_scenario("line")]
    batch = twr.batch.simulate_batch(runs, horizon=2.0, controller=["mrac", "lqr"])
    assert len(batch) == 2 and "2 runs" in repr(batch)
    assert batch.controllers == ["mrac", "lqr"]
    assert batch.signal("x_e").shape == (2, batch.time.size)
    np.testing.assert_allclose(
        batch.final_position_error,
        np.hypot(batch.signal("x_e")[:, -1], batch.signal("y_e")[:, -1]),
        rtol=1e-12)
    with pytest.raises(ValueError, match="^label: no output or state named "
                                         "'mrac_K1\\[0,0\\]' in the loop of"
                                         " run 1"):
        batch.signal("mrac_K1[0,0]")
    with pytest.raises(ValueError, match="^state_labels: the runs have"):
        batch.states
    with pytest.raises(ValueError, match="^i: expected a run index"):
        batch.response(2)
    assert batch.response(-1).states.shape[0] == 6      # lqr: robots only
    metrics = batch.metrics()
    assert len(metrics) == 2
    assert metrics[1]["final_position"] == pytest.approx(
        batch.final_position_error[1], rel=1e-12)
    K1, K2 = twr.batch.simulate_batch([PAPER] * 2, horizon=2.0).final_gains()
    ref = twr.simulate(PAPER, horizon=2.0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(K1[1].ravel(), ref.states[6:12, -1], atol=1e-6)
    assert K2.shape == (2, 2, 3)


def test_state_layout_is_the_loops_own():
    """One description of the layout: the loop's state_labels."""
    loop, _ = twr.build_loop(PAPER.replace(robot=twr.RobotOptions(
        time_constant=0.1)))
    code = LoopCode(loop)
    assert code.state_labels == list(loop.state_labels)
    batch = twr.batch.simulate_batch(PAPER.replace(robot=twr.RobotOptions(
        time_constant=0.1)), horizon=0.5)
    assert batch.state_labels == list(loop.state_labels)


def mutated(**changes):
    """A paper scenario with fields set after creation (not checked then).

    `Scenario` checks its fields when created, so a bad value can only
    reach the batch engine by assignment; the engine must check it too.
    """
    scenario = PAPER.replace()
    for name, value in changes.items():
        setattr(scenario, name, value)
    return scenario


BAD = [
    ({"scenarios": []}, ValueError, r"^scenarios: needs at least one"),
    ({"scenarios": "paper"}, TypeError, r"^scenarios: expected a Scenario"),
    ({"scenarios": [PAPER, 3]}, TypeError, r"^scenarios\[1\]: expected a "
                                           r"Scenario"),
    ({"scenarios": [PAPER, mutated(posture_a=(0.0, np.nan, 0.0))]},
     ValueError, r"^scenarios\[1\]\.posture_a: has non-finite"),
    ({"scenarios": [PAPER, mutated(posture_b=(0.0, 1.0))]},
     ValueError, r"^scenarios\[1\]\.posture_b: expected 3 entries"),
    ({"scenarios": [mutated(Am=np.diag([-1.0, 1.0, -2.0]))]},
     ValueError, r"^scenarios\[0\]\.Am: not Hurwitz"),
    ({"scenarios": [PAPER, mutated(K1_0=np.eye(3))]},
     ValueError, r"^scenarios\[1\]\.K1_0: expected shape 2x3"),
    ({"scenarios": [PAPER, mutated(gamma_x=np.nan)]},
     ValueError, r"^scenarios\[1\]\.gamma_x: must be finite"),
    ({"scenarios": [PAPER, mutated(Q=PAPER.Q + 1j * np.eye(3))]},
     ValueError, r"^scenarios\[1\]\.Q: must be real"),
    ({"scenarios": [PAPER, PAPER.replace(horizon=10.0)], "horizon": None},
     ValueError, r"^horizon: the scenarios have different horizons"),
    ({"scenarios": [PAPER, mutated(output_spacing="0.01")]}, TypeError,
     r"^scenarios\[1\]\.output_spacing: expected a real number"),
    ({"scenarios": [PAPER, PAPER.replace(output_spacing=0.02)],
      "horizon": 1.0}, ValueError,
     r"^timepts: the scenarios have different output_spacing"),
    ({"horizon": 1.0, "timepts": [0.0, 1.0]}, ValueError,
     r"^horizon: give horizon or timepts"),
    ({"timepts": [0.0, 2.0, 1.0]}, ValueError, r"^timepts: needs at least 2"),
    ({"horizon": -1.0}, ValueError, r"^horizon: must be"),
    ({"controller": "pid"}, ValueError, r"^controller: unknown name 'pid'"),
    ({"controller": ["mrac"] * 3}, ValueError, r"^controller: expected one "
                                               r"controller or 1"),
    ({"controller": 3}, TypeError, r"^controller: expected a name"),
    ({"engine": "gpu"}, ValueError, r"^engine: simulate_batch runs one of "
                                    r"'auto', 'compiled_dopri', 'compiled', "
                                    r"'generated'; got 'gpu'$"),
    ({"engine": "python"}, ValueError, r"^engine: simulate_batch runs one of"
                                       r".*the batch's Python engine is "
                                       r"'generated'"),
    ({"engine": "numba"}, ValueError, r"^engine: .*former 'numba' is "
                                      r"'compiled_dopri'"),
    ({"engine": "compiled_dopri", "method": "LSODA"}, ValueError,
     r"^method: the compiled integrator \(engine='compiled_dopri'\) runs "
     r"'RK45' or 'DOP853', got 'LSODA'"),
    ({"method": "rk45"}, ValueError, r"^method: unknown solve_ivp method"),
    ({"rtol": 0.0}, ValueError, r"^rtol: must be > 0"),
    ({"atol": "1e-9"}, TypeError, r"^atol: expected a real number"),
    ({"max_step": -1.0}, ValueError, r"^max_step: must be > 0"),
    ({"guards": {"gain_bound": 1.0}}, TypeError, r"^guards: expected"),
    ({"guards": mc.Guards(max_wall_time=1.0)}, ValueError,
     r"^guards: max_wall_time"),
    ({"guards": mc.Guards(state_bound=1.0)}, ValueError,
     r"^guards: state_bound"),
    ({"guards": mc.Guards(bounds={"nope": 1.0})}, ValueError,
     r"^guards: bounds\['nope'\]"),
    ({"gain_bound": 1.0}, TypeError, "gain_bound"),
    ({"parallel": 1}, TypeError, r"^parallel: expected a bool"),
]


@pytest.mark.parametrize("kwargs, error, message", BAD,
                         ids=[f"{i}-{b[2][1:12]}" for i, b in enumerate(BAD)])
def test_bad_input_names_the_argument(kwargs, error, message):
    kwargs = dict(kwargs)
    scenarios = kwargs.pop("scenarios", [PAPER])
    if "timepts" not in kwargs:
        kwargs.setdefault("horizon", 1.0)
    with pytest.raises(error, match=message):
        twr.batch.simulate_batch(scenarios, **kwargs)


def test_fused_bad_input():
    with pytest.raises(ValueError, match=r"^engine: fused_loop runs one of "
                                         r"'auto', 'generated', 'compiled'; "
                                         r"got 'yes'"):
        twr.batch.fused_loop(PAPER, engine="yes")
    with pytest.raises(ValueError, match=r"^engine: fused_loop runs one of"):
        twr.batch.fused_loop(PAPER, engine="python")
    with pytest.raises(TypeError, match=r"^name: expected a str"):
        twr.batch.fused_loop(PAPER, name=3)
    with pytest.raises(ValueError, match=r"^engine: simulate_fused runs one "
                                         r"of 'auto', 'python', 'generated', "
                                         r"'compiled'; got 'scipy'"):
        twr.batch.simulate_fused(PAPER, horizon=1.0, engine="scipy")
    with pytest.raises(ValueError, match=r"^engine: simulate_fused runs one "
                                         r"of .*'compiled_dopri'.*many runs"):
        twr.batch.simulate_fused(PAPER, horizon=1.0, engine="compiled_dopri")
    with pytest.raises(TypeError, match="unexpected keyword argument 'jit'"):
        twr.batch.simulate_fused(PAPER, horizon=1.0, jit=False)
