"""The batch runners' report of how each run ended (engine/runners.py)."""

import mrac_control as mc
from mrac_control import twr
from mrac_control.sim._watch import STATUS_REASONS


def test_a_spent_step_budget_is_status_3_on_the_solve_ivp_engines():
    # the paper's 30 s take 175 steps: 2 s take more than 5
    batch = twr.batch.simulate_batch(
        twr.paper_scenario(), horizon=2.0, engine="generated",
        controller="kanayama", guards=mc.Guards(max_steps=5, on_divergence="flag"))
    assert batch.status.tolist() == [3] and STATUS_REASONS[3] == "steps"
    assert 0.0 < batch.t_stop[0] < 2.0 and batch.diverged[0]
