"""A run whose derivative is not finite at t0 ends at once, reported.

`solve_ivp` picks its first step from the derivative at t0; a NaN there
makes that step NaN and its step loop never ends (it hung for minutes).
Every engine now stops at t0 with reason ``'solver'``, naming the state.
The block: x' = a x with a = NaN, x(0) = 1.
"""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control.kernel import Kernel, kernel_system
from mrac_control.sim._watch import start_step


def _pack(params, horizon):
    return np.array([params["a"]])


def nan_update(t, x, u, theta, dx):
    dx[0] = theta[0] * x[0]


def nan_output(t, x, u, theta, y):
    y[0] = x[0]


def _loop():
    block = kernel_system(Kernel(nan_update, nan_output, _pack),
                          {"a": np.nan}, inputs=[], outputs=["y"],
                          states=["x"], name="nan_block",
                          initial_state=[1.0])
    return ct.interconnect([block], inputs=[], outputs=["y"], name="nan_loop")


@pytest.mark.parametrize("engine", ["python", "generated", "compiled"])
def test_a_nan_derivative_at_the_start_stops_the_run_at_once(engine):
    if engine == "compiled":
        pytest.importorskip("numba")
    timepts = np.linspace(0.0, 1.0, 11)
    with pytest.raises(mc.DivergenceError, match=r"^simulation diverged at "
                       r"t = 0: the solver stopped.*nan_block_x"):
        mc.simulate(_loop(), timepts, engine=engine)
    flagged = mc.simulate(_loop(), timepts, engine=engine,
                          guards=mc.Guards(on_divergence="flag"))
    assert flagged.diverged and flagged.divergence.reason == "solver"
    assert flagged.divergence.time == 0.0


def test_the_first_step_is_given_only_for_a_bad_start():
    assert start_step(lambda: np.array([1.0, -2.0]), 0.0, 10.0) == {}
    assert start_step(lambda: np.array([np.nan]), 0.0, 10.0) == {
        "first_step": pytest.approx(1e-2)}
    assert start_step(lambda: np.array([np.inf]), 2.0, 4.0) == {
        "first_step": pytest.approx(2e-3)}

    def raising():
        raise ZeroDivisionError
    assert "first_step" in start_step(raising, 0.0, 1.0)


def test_a_sampled_loop_with_a_nan_derivative_ends_reported():
    # the plant x' = a x + u, a = NaN, under u = -2 y every 0.1 s: the
    # first interval fails, so nothing is recorded but the report
    plant = ct.nlsys(lambda t, x, u, params: np.array([np.nan]) * x + u,
                     lambda t, x, u, params: x, states=1, inputs="u",
                     outputs="y", name="plant")
    gain = ct.ss([], [], [], -2.0, inputs="y", outputs="u", dt=0.1)
    loop = mc.sampled_system(plant, gain)
    with pytest.raises(mc.DivergenceError, match="the solver stopped"):
        mc.simulate(loop, np.linspace(0.0, 1.0, 11), 0.0, [1.0])
    flagged = mc.simulate(loop, np.linspace(0.0, 1.0, 11), 0.0, [1.0],
                          guards=mc.Guards(on_divergence="flag"))
    assert flagged.diverged and flagged.divergence.reason == "solver"
    assert np.size(flagged.time) == 0
