"""One simulation service: the same run on every engine, one set of guards.

`mc.simulate(..., engine=)` runs a loop on python-control, on generated
Python code or on compiled code. Each engine is checked against numbers
derived apart from the package (a matrix exponential, a closed-form
first-order response, scipy's own solver) and against the others: the
same response and the same `DivergenceError` (reason, signal, time).
"""

import os
import subprocess
import sys
import textwrap

import control as ct
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

import mrac_control as mc
from mrac_control import twr
from mrac_control.examples.astrom import _siso_blocks
from mrac_control.kernel.kernel import Kernel, kernel_system
from mrac_control.kernel.jit import numba_available
from mrac_control.sim.response import (DEFAULT_ATOL, DEFAULT_RTOL,
                                       SIMULATE_ENGINES)

ENGINES = [pytest.param(e, marks=pytest.mark.skipif(
    e == "compiled" and not numba_available(), reason="needs numba"))
    for e in SIMULATE_ENGINES]
T = np.linspace(0.0, 10.0, 101)
AM = np.array([[0.0, 1.0], [-4.0, -4.0]])
BM = np.array([[0.0], [4.0]])


def motor_loop():
    plant = ct.ss([[0, 1], [0, -1]], [[0], [16]], np.eye(2), 0,
                  name="motor")
    law, loop = mc.create_mrac_iosystem(
        plant, mc.reference_model(AM, BM), state_signals=["y[0]", "y[1]"],
        input_signals=["u[0]"])
    return loop


@pytest.mark.parametrize("engine", ENGINES)
def test_the_reference_model_state_is_the_matrix_exponential_answer(engine):
    # xm' = Am xm + Bm r, xm(0) = 0, r = 1: xm = (e^{Am t} - I) Am^-1 Bm
    loop = motor_loop()
    resp = mc.simulate(loop, T, 1.0, engine=engine, rtol=1e-10, atol=1e-12)
    rows = [list(resp.state_labels).index(f"refmodel_xm[{i}]")
            for i in range(2)]
    exact = np.column_stack([
        (scipy.linalg.expm(AM * t) - np.eye(2)) @ np.linalg.solve(AM, BM)
        for t in T])
    np.testing.assert_allclose(resp.states[rows], exact, atol=1e-8)


@pytest.mark.parametrize("engine", ENGINES[1:])
def test_every_engine_gives_python_controls_response(engine):
    loop = motor_loop()
    ref = mc.simulate(loop, T, 1.0)
    got = mc.simulate(loop, T, 1.0, engine=engine)
    assert list(got.state_labels) == list(ref.state_labels)
    scale = np.maximum(np.abs(ref.states).max(axis=1, keepdims=True), 1.0)
    assert np.abs(got.states - ref.states).max() / scale.max() < 1e-6
    np.testing.assert_allclose(got.outputs, ref.outputs, atol=1e-6)


def _fourth_accepted_step():
    """scipy's own RK45 on the loop's dynamics: the time of step 4."""
    loop = motor_loop()
    x0 = mc.initial_state(loop)
    solver = scipy.integrate.RK45(
        lambda t, x: loop.dynamics(t, x, [1.0]), 0.0, x0, 10.0, rtol=1e-6,
        atol=1e-9)
    for _ in range(4):
        solver.step()
    return solver.t


@pytest.mark.parametrize("engine", ENGINES)
def test_a_spent_step_budget_is_the_same_report_on_every_engine(engine):
    # max_steps = 3: the run stops on the 4th accepted step, the signal
    # is the state that changes fastest there (the plant's velocity)
    with pytest.raises(mc.DivergenceError) as info:
        mc.simulate(motor_loop(), T, 1.0, engine=engine,
                    guards=mc.Guards(max_steps=3))
    err = info.value
    assert err.reason == "steps"
    assert err.signal == "motor_x[1]"
    assert err.time == pytest.approx(_fourth_accepted_step(), rel=1e-9)
    assert "budget of 3 solver steps" in str(err)
    assert err.response is not None and err.response.time[-1] <= err.time


def _gain_crossing(bound):
    """When K1[0,0] first reaches `bound`, from a tight reference run."""
    fine = np.linspace(0.0, 2.0, 20001)
    resp = mc.simulate(motor_loop(), fine, 1.0, rtol=1e-11, atol=1e-13,
                       guards=mc.Guards(gain_bound=None))
    k = list(resp.state_labels).index("mrac_K1[0,0]")
    first = int(np.flatnonzero(np.abs(resp.states[k]) >= bound)[0])
    return fine[first]


@pytest.mark.parametrize("engine", ENGINES)
def test_a_gain_bound_is_the_same_report_on_every_engine(engine):
    with pytest.raises(mc.DivergenceError) as info:
        mc.simulate(motor_loop(), T, 1.0, engine=engine,
                    guards=mc.Guards(gain_bound=1.01))
    err = info.value
    assert (err.reason, err.signal, err.bound) == ("bound", "mrac_K1[0,0]",
                                                   1.01)
    # the compiled engine stops at the end of the step that crosses
    assert err.time == pytest.approx(_gain_crossing(1.01), abs=2e-3)


@pytest.mark.parametrize("engine", ENGINES)
def test_flagged_runs_carry_the_error(engine):
    resp = mc.simulate(motor_loop(), T, 1.0, engine=engine,
                       guards=mc.Guards(gain_bound=1.01,
                                        on_divergence="flag"))
    assert resp.diverged and resp.divergence.reason == "bound"
    assert resp.time[-1] <= resp.divergence.time


@pytest.mark.parametrize("engine", ENGINES)
def test_an_output_bound_is_the_same_report_on_every_engine(engine):
    # the output x[0] (the motor's angle) rises from 0 towards r = 1
    fine = np.linspace(0.0, 1.0, 100001)
    ref = mc.simulate(motor_loop(), fine, 1.0, rtol=1e-11, atol=1e-13)
    angle = np.abs(ref.outputs[list(ref.output_labels).index("x[0]")])
    crossing = fine[int(np.flatnonzero(angle >= 0.5)[0])]
    with pytest.raises(mc.DivergenceError) as info:
        mc.simulate(motor_loop(), T, 1.0, engine=engine,
                    guards=mc.Guards(bounds={"x[0]": 0.5}))
    err = info.value
    assert (err.reason, err.signal, err.bound) == ("bound", "x[0]", 0.5)
    assert err.time == pytest.approx(crossing, abs=2e-3)


@pytest.mark.parametrize("engine", ENGINES)
def test_an_output_that_starts_beyond_its_bound_is_refused_on_every_engine(
        engine):
    # the motor starts at angle 0.8 (its state y[0]), so the output x[0]
    # is 0.8 at t = 0, beyond a bound of 0.5
    loop = motor_loop()
    x0 = mc.initial_state(loop)
    x0[list(loop.state_labels).index("motor_x[0]")] = 0.8
    with pytest.raises(ValueError, match=r"^bounds\['x\[0\]'\]: "
                                         r"initial_state has x\[0\] = 0\.8, "
                                         r"already outside the bound 0\.5"):
        mc.simulate(loop, T, 1.0, x0, engine=engine,
                    guards=mc.Guards(bounds={"x[0]": 0.5}))


def test_a_bound_on_no_signal_is_refused():
    with pytest.raises(ValueError, match=r"^bounds: no state or output "
                       r"named 'v'"):
        mc.simulate(motor_loop(), T, 1.0, engine="generated",
                    guards=mc.Guards(bounds={"v": 10.0}))


def test_a_wall_time_budget_is_refused_by_the_generated_engines():
    with pytest.raises(ValueError, match=r"^guards: max_wall_time"):
        mc.simulate(motor_loop(), T, 1.0, engine="generated",
                    guards=mc.Guards(max_wall_time=5.0))


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(engine="numba"), ValueError, r"^engine: mc.simulate runs one of "
                                       r"'python', 'generated', 'compiled'; "
                                       r"got 'numba'"),
    (dict(engine="compiled_dopri"), ValueError, r"^engine: mc.simulate "
     r"runs one of .*; got 'compiled_dopri'; the compiled integrator runs "
     r"many runs at once in mrac_control.twr.batch.simulate_batch"),
    (dict(method="LSODX"), ValueError, r"^method: unknown solve_ivp method"),
    (dict(guards={"gain_bound": 1}), TypeError, r"^guards: expected"),
    (dict(params=[1]), TypeError, r"^params: expected a dict"),
    (dict(rtol=-1), ValueError, r"^rtol"),
])
def test_bad_arguments_name_themselves(kwargs, error, match):
    with pytest.raises(error, match=match):
        mc.simulate(motor_loop(), T, 1.0, **kwargs)


@pytest.mark.parametrize("fields, match", [
    (dict(gain_bound=-1.0), r"^gain_bound"),
    (dict(max_steps=0), r"^max_steps"),
    (dict(on_divergence="ignore"), r"^on_divergence"),
    (dict(bounds={"x": 0.0}), r"^bounds\['x'\]"),
])
def test_guards_check_their_fields(fields, match):
    with pytest.raises(ValueError, match=match):
        mc.Guards(**fields)


def test_the_documented_defaults():
    assert (DEFAULT_RTOL, DEFAULT_ATOL) == (1e-6, 1e-9)
    assert mc.Guards() == mc.Guards(gain_bound="auto", bounds=None,
                                    max_steps="auto", max_wall_time="auto",
                                    on_divergence="raise")


# -- a plain python-control block's params reach it on every engine ------

def _first_order_loop():
    # x' = -a x + u: with u = 1, x(0) = 0, x(1) = (1 - e^{-a}) / a
    block = ct.nlsys(lambda t, x, u, p: -p["a"] * x + u[0],
                     lambda t, x, u, p: x, inputs=["u"], outputs=["y"],
                     states=["x"], params={"a": 1.0}, name="lag")
    return ct.interconnect([block], inputs=["u"], outputs=["y"], name="loop")


@pytest.mark.parametrize("engine", ["python", "generated"])
def test_call_params_reach_a_plain_block(engine):
    t = np.linspace(0.0, 1.0, 11)
    for a in (3.0, 1.0, 3.0):       # twice a, so no cache keeps the first
        resp = mc.simulate(_first_order_loop(), t, 1.0, params={"a": a},
                           engine=engine, rtol=1e-10, atol=1e-12)
        assert resp.outputs[-1] == pytest.approx((1 - np.exp(-a)) / a,
                                                 rel=1e-8)


@pytest.mark.skipif(not numba_available(), reason="needs numba")
def test_the_compiled_engine_refuses_a_block_it_cannot_compile():
    with pytest.raises(ImportError, match=r"^engine: 'compiled' needs a "
                       r"loop of kernel blocks"):
        mc.simulate(_first_order_loop(), [0.0, 1.0], 1.0, engine="compiled")


# -- a kernel's declared feedthrough is checked when it is built ---------

def _passes_input(t, x, u, theta, y):
    y[0] = x[0] + u[0]
    y[1] = x[0]


def _integrator(t, x, u, theta, dx):
    dx[0] = u[0]


def _block(feedthrough):
    return kernel_system(Kernel(_integrator, _passes_input,
                                lambda params, horizon: np.zeros(0),
                                feedthrough=feedthrough),
                         inputs=["u"], outputs=["y", "x"], states=["x"],
                         name="probe")


def test_a_kernel_that_reads_an_input_it_declares_unread_is_refused():
    with pytest.raises(ValueError, match=r"^feedthrough: the kernel of "
                       r"block 'probe' declares outputs \[0\]"):
        _block(False)
    with pytest.raises(ValueError, match=r"declares outputs \[0\]"):
        _block((1,))


def test_a_kernel_that_declares_its_feedthrough_rightly_is_accepted():
    assert _block(True).noutputs == 2
    assert _block((0,)).noutputs == 2


# -- the gains every law declares are guarded ----------------------------

def _gain_names(sys):
    return [s for s, flag in zip(sys.state_labels, mc.gain_layout(sys))
            if flag]


def test_every_law_declares_its_adaptive_gains():
    assert _gain_names(mc.mit_rule_law(2.0)) == ["theta1", "theta2"]
    indirect = mc.indirect_adaptive_law(-np.eye(2), np.eye(2),
                                        A_0=np.zeros((2, 2)), B_0=np.eye(2))
    assert _gain_names(indirect) == ([f"A_hat[{i},{j}]" for i in range(2)
                                      for j in range(2)]
                                     + [f"B_hat[{i},{j}]" for i in range(2)
                                        for j in range(2)])
    l1 = mc.l1_adaptive_law(-np.eye(2), np.eye(2)[:, :1])
    assert _gain_names(l1) == [f"predictor_Omega[0,{c}]" for c in range(3)]
    law = mc.adaptive_law(np.eye(2)[:, :1], np.eye(2), features=mc.shl(2))
    assert _gain_names(law) == list(law.state_labels)        # K1, K2, W, V
    assert any(s.startswith("V[") for s in _gain_names(law))
    sampled = mc.adaptive_law(np.eye(2)[:, :1], np.eye(2), dt=0.01)
    assert _gain_names(sampled) == list(sampled.state_labels)
    # a plant or a reference model has none
    assert not mc.gain_layout(mc.reference_model(AM, BM)).any()


def _mit_loop(gamma):
    plant, model = _siso_blocks()
    law = mc.mit_rule_law(1.0, gamma=gamma)
    loop = ct.interconnect([plant, model, law], inputs=["r"],
                           outputs=["y", "ym", "u"], name="astrom")
    return loop


@pytest.mark.parametrize("engine", ENGINES)
def test_an_mit_rule_run_that_runs_away_stops_at_its_gain_bound(engine):
    # gain_bound='auto' once guarded no MIT-rule state: with a learning
    # rate of 1e6 the run ground on for minutes
    t = np.linspace(0.0, 5.0, 51)
    with pytest.raises(mc.DivergenceError) as info:
        mc.simulate(_mit_loop(1e6), t, 1.0, engine=engine,
                    guards=mc.Guards(gain_bound=5.0))
    assert info.value.reason == "bound"
    assert info.value.signal in ("mit_theta1", "mit_theta2")


def test_the_sampled_paper_run_past_its_stability_limit_stops_early():
    # Ts = 0.23 s is past the sampled MRAC's limit (about 0.227 s): the
    # run once took 241 s to fail; the default guards stop it when K1
    # passes 100 (the default bound of the paper's gains)
    with pytest.raises(mc.DivergenceError) as info:
        twr.simulate(twr.paper_scenario(), horizon=60.0, sample_time=0.23)
    err = info.value
    assert err.reason == "bound" and err.bound == 100.0
    assert err.signal.startswith("mrac_K")
    assert err.time < 30.0


def test_the_sampled_loop_bounds_the_commands_by_default():
    with pytest.raises(mc.DivergenceError) as info:
        twr.simulate(twr.paper_scenario(), horizon=60.0, sample_time=0.23,
                     guards=mc.Guards(gain_bound=None))
    assert info.value.signal in ("u_a", "r_a")
    assert info.value.bound == twr.guards.DEFAULT_VELOCITY_BOUND


# -- a kernel defined outside a file (a notebook cell, python -) ---------

USER_KERNEL = textwrap.dedent("""
    import numpy as np, control as ct
    import mrac_control as mc
    from mrac_control.kernel import Kernel, kernel_system
    from mrac_control.kernel.jit import jitable

    @jitable
    def decay(t, x, u, theta, dx):
        dx[0] = -theta[0] * x[0] + u[0]

    @jitable
    def read(t, x, u, theta, y):
        y[0] = x[0]

    def pack(params, horizon):
        return np.array([params["a"]], dtype=float)

    block = kernel_system(Kernel(decay, read, pack, feedthrough=False),
                          {"a": 2.0}, inputs=["u"], outputs=["y"],
                          states=["x"], name="lag")
    loop = ct.interconnect([block], inputs=["u"], outputs=["y"])
    t = np.linspace(0.0, 1.0, 11)
    for engine in ENGINES:
        y = mc.simulate(loop, t, 1.0, engine=engine, rtol=1e-10,
                        atol=1e-12).outputs[-1]
        print(engine, repr(float(y)))
""")


def _engines_here():
    return [e for e in SIMULATE_ENGINES[1:]
            if e != "compiled" or numba_available()]


def test_a_kernel_from_standard_input_runs_on_the_generated_engines(
        tmp_path):
    script = f"ENGINES = {_engines_here()!r}\n" + USER_KERNEL
    done = subprocess.run(
        [sys.executable, "-"], input=script, capture_output=True, text=True,
        env={**os.environ, "MRAC_CONTROL_CACHE": str(tmp_path)}, timeout=600)
    assert done.returncode == 0, done.stderr
    got = dict(line.split() for line in done.stdout.splitlines())
    assert set(got) == set(_engines_here())
    for value in got.values():      # x(1) = (1 - e^{-2}) / 2
        assert float(value) == pytest.approx((1 - np.exp(-2.0)) / 2,
                                             rel=1e-8)


def test_a_kernel_from_a_notebook_cell_runs_on_the_generated_engine(
        tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    notebook = nbformat.v4.new_notebook()
    notebook.cells = [
        nbformat.v4.new_code_cell(
            f"import os\nos.environ['MRAC_CONTROL_CACHE'] = {str(tmp_path)!r}"
            f"\nENGINES = ['generated']"),
        nbformat.v4.new_code_cell(USER_KERNEL)]
    nbclient.NotebookClient(notebook, timeout=600,
                            kernel_name="python3").execute()
    text = notebook.cells[1].outputs[0]["text"]
    engine, value = text.split()
    assert engine == "generated"
    assert float(value) == pytest.approx((1 - np.exp(-2.0)) / 2, rel=1e-8)


# -- the generated modules' cache ----------------------------------------

def test_old_cache_entries_are_evicted_with_their_compiled_files(tmp_path):
    from mrac_control.engine.codegen import CACHE_MAX_AGE, evict_old_entries

    cache = tmp_path / "__pycache__"
    cache.mkdir()
    now = 1e9
    for name, age in (("mrac_loop_old_jit", CACHE_MAX_AGE + 1),
                      ("mrac_loop_new_jit", CACHE_MAX_AGE - 1)):
        module = tmp_path / f"{name}.py"
        module.write_text("x = 1\n")
        os.utime(module, (now - 86400 * age,) * 2)
        (cache / f"{name}.rhs-12.py311.nbi").write_text("")
    (tmp_path / "unrelated.py").write_text("")
    os.utime(tmp_path / "unrelated.py", (0, 0))
    assert evict_old_entries(tmp_path, now=now) == ["mrac_loop_old_jit"]
    assert sorted(p.name for p in tmp_path.glob("*.py")) == [
        "mrac_loop_new_jit.py", "unrelated.py"]
    assert [p.name for p in cache.iterdir()] == [
        "mrac_loop_new_jit.rhs-12.py311.nbi"]


def test_a_generated_module_names_the_package_version(tmp_path, monkeypatch):
    from mrac_control.engine.codegen import LoopCode

    monkeypatch.setenv("MRAC_CONTROL_CACHE", str(tmp_path))
    module = LoopCode(motor_loop()).module(False)
    first = open(module.__file__).readline()
    assert first.startswith(f"# mrac_control {mc.__version__}, equations: ")


def test_the_integrator_template_is_a_string_with_no_marker():
    from mrac_control.engine import dopri as _dopri

    for method in _dopri.METHODS:
        assert "def integrate_run(" in _dopri.source(method)
        assert "# --- template ---" not in _dopri.source(method)
    assert _dopri.SOURCE == _dopri.source("RK45")
    assert _dopri.__all__ == ["SOURCE", "DRIVER", "METHODS", "source"]


# -- twr.simulate on every engine ----------------------------------------

@pytest.fixture(scope="module")
def paper_on_python():
    return twr.simulate(twr.paper_scenario(), horizon=10.0)


@pytest.mark.parametrize("engine", ENGINES[1:])
def test_the_paper_loop_is_the_same_on_every_engine(engine, paper_on_python):
    got = twr.simulate(twr.paper_scenario(), horizon=10.0, engine=engine)
    assert list(got.state_labels) == list(paper_on_python.state_labels)
    np.testing.assert_allclose(got.states, paper_on_python.states,
                               rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("engine", ENGINES)
def test_windup_is_the_same_report_on_every_engine(engine):
    # 1 rad/s wheels deliver R w = 0.1 m/s; at t = 0 the paper's MRAC
    # commands u_a = u_b - x_e-feedback = 2 - 1 = 1 m/s (x_e(0) = -1,
    # K1(0) = eye(2, 3)), so the windup bound is 10 max(0.1, 1) = 10
    robot = twr.RobotOptions(max_wheel_speed=1.0)
    scenario = twr.paper_scenario().replace(robot=robot)
    with pytest.raises(mc.DivergenceError) as info:
        twr.simulate(scenario, engine=engine)
    err = info.value
    assert (err.reason, err.signal) == ("windup", "u_a")
    assert err.bound == pytest.approx(10.0)
    assert 0.9 < err.time < 1.0


def test_the_sampled_loop_refuses_another_engine():
    with pytest.raises(ValueError, match=r"^engine: the sampled loop"):
        twr.simulate(twr.paper_scenario(), horizon=1.0, sample_time=0.05,
                     engine="compiled")
