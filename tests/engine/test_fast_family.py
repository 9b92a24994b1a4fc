"""The MRAC family runs on the fast path: generated code, same answers.

Each benchmark of `mrac_control.examples` builds its loop from the
package's kernel blocks and integrates it with python-control. The loop
and its arguments are captured as they reach
`control.input_output_response` and simulated again with
the compiled engine's `input_output_response`, which generates the right-hand side from
the same blocks: the responses agree to solver tolerance, and every
block compiles (no block falls back to Python).
"""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import examples
from mrac_control.engine.codegen import LoopCode
from mrac_control.engine.response import input_output_response
from mrac_control.kernel.jit import numba_available

TIGHT = {"rtol": 1e-10, "atol": 1e-12}

CASES = {
    "wing-rock-features": lambda: examples.wing_rock(horizon=10.0, **TIGHT),
    "wing-rock-plain": lambda: examples.wing_rock(horizon=10.0, features=False,
                                                  **TIGHT),
    "wing-rock-rbf": lambda: examples.wing_rock(
        horizon=10.0, features=mc.rbf(np.array([[a, b] for a in (-0.5, 0, 0.5)
                                          for b in (-0.5, 0, 0.5)]), 0.5,
                                bias=True), **TIGHT),
    "wing-rock-shl": lambda: examples.wing_rock(horizon=10.0, features=mc.shl(4),
                                                **TIGHT),
    "wing-rock-projection": lambda: examples.wing_rock(
        horizon=10.0, modification=mc.projection(5.0), **TIGHT),
    "indirect": lambda: examples.mass_spring_damper(horizon=10.0),
    "mit": lambda: examples.astrom_mit(1.0, horizon=20.0, **TIGHT),
    "lyapunov-rule": lambda: examples.astrom_lyapunov(1.0, horizon=20.0, **TIGHT),
    "l1": lambda: examples.l1_benchmark(horizon=5.0),
    "satellite": lambda: examples.satellite_spin(horizon=5.0),
}


def capture(monkeypatch, run):
    """Run a benchmark; return the arguments of its simulation."""
    calls = []
    original = ct.input_output_response

    def recording(sys, T, U=0.0, X0=0.0, params=None, **kwargs):
        # the guards' event and error handling are not the loop's
        plain = {k: v for k, v in kwargs.items() if k != "ignore_errors"}
        plain["solve_ivp_kwargs"] = {
            k: v for k, v in kwargs.get("solve_ivp_kwargs", {}).items()
            if k != "events"}
        calls.append((sys, np.asarray(T), U, X0, params, plain))
        return original(sys, T, U, X0, params, **kwargs)

    monkeypatch.setattr(ct, "input_output_response", recording)
    result = run()
    monkeypatch.undo()
    return calls[-1], result


@pytest.mark.parametrize("name", CASES)
def test_benchmark_runs_on_generated_code(name, monkeypatch):
    (sys_, T, U, X0, params, kwargs), _ = capture(monkeypatch, CASES[name])
    code = LoopCode(sys_)
    assert code.jit == numba_available(), name  # every block compiles
    options = kwargs.get("solve_ivp_kwargs", {})
    ref = ct.input_output_response(sys_, T, U, X0, params, **kwargs)
    got = input_output_response(
        sys_, T, U, X0, params, rtol=options.get("rtol", 1e-6),
        atol=options.get("atol", 1e-9), gain_bound=None)
    assert list(got.state_labels) == list(ref.state_labels)
    assert list(got.output_labels) == list(ref.output_labels)
    scale = np.maximum(np.abs(ref.states).max(axis=1, keepdims=True), 1.0)
    np.testing.assert_array_less(np.abs(got.states - ref.states) / scale,
                                 1e-6)
    np.testing.assert_allclose(got.outputs, ref.outputs,
                               atol=1e-6 * max(1.0, np.abs(ref.outputs).max()))


def test_params_reach_the_generated_code():
    """python-control's params vary a block without rebuilding: gamma_w."""
    loop, x0, law = examples.wing_rock_loop(True)
    T = np.linspace(0, 5, 501)
    for gamma_w in (1.0, 10.0):
        ref = ct.input_output_response(loop, T, 0.0, x0,
                                       params={"gamma_w": gamma_w},
                                       solve_ivp_kwargs=TIGHT)
        got = input_output_response(loop, T, 0.0, x0,
                                         params={"gamma_w": gamma_w}, **TIGHT)
        np.testing.assert_allclose(got.states, ref.states, atol=1e-7)


def test_input_output_response_bad_input():
    loop, x0, _ = examples.wing_rock_loop(False)
    with pytest.raises(TypeError, match="^sys: expected"):
        input_output_response(ct.ss(-1, 1, 1, 0), [0, 1])
    with pytest.raises(ValueError, match="^timepts: must be at least two"):
        input_output_response(loop, [0.0], 0.0, x0)
    with pytest.raises(ValueError, match="^initial_state: expected"):
        input_output_response(loop, [0.0, 1.0], 0.0, x0[:3])
    with pytest.raises(TypeError, match="^params: expected a dict"):
        input_output_response(loop, [0.0, 1.0], 0.0, x0, params=[1])
