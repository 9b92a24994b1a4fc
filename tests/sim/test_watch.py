"""The reports of `sim._watch` on a run whose budget ran out."""

import control as ct
import numpy as np
import pytest

from mrac_control.sim.guards import DivergenceError, guarded_response


def test_a_spent_budget_reports_the_mean_step_from_the_first_time():
    # x' = -x from x = 1 at t0 = 2 (not 0): x = exp(-(t - 2)); the run
    # stops after the step that exceeds the budget of 5, the 6th, and
    # reports the mean of those steps, (t - t0) / 6 (solve_ivp at its
    # default rtol 1e-3)
    decay = ct.nlsys(lambda t, x, u, p: -x, None, inputs=0,
                     states=["x[0]", "law_K1[0,0]"], outputs=2, name="toy")
    with pytest.raises(DivergenceError) as info:
        guarded_response(decay, np.linspace(2.0, 12.0, 3), 0.0,
                         np.array([1.0, 0.5]), max_steps=5)
    error = info.value
    assert error.reason == "steps" and 2.0 < error.time < 12.0
    assert error.value == pytest.approx(np.exp(-(error.time - 2.0)), rel=5e-3)
    assert f"(mean step {(error.time - 2.0) / 6:.3g});" in str(error)
    assert f"(d/dt = {-error.value:.3g})" in str(error)
