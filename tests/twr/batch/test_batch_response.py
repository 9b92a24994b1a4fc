"""BatchResponse: what each run of a batch reports about itself."""

from mrac_control import twr

PAPER = twr.paper_scenario()


def test_each_run_names_its_engine_controller_and_status():
    # the Python engine (no compile); two controllers: two loops
    runs = [PAPER, PAPER.replace(posture_a=(0.5, 3.0, 1.0))]
    batch = twr.batch.simulate_batch(runs, horizon=0.2, engine="generated",
                                     controller="kanayama")
    assert batch.engine == ["generated", "generated"]
    assert batch.controllers == ["kanayama", "kanayama"]
    assert batch.status.tolist() == [0, 0] and not batch.diverged.any()
