"""The runs of a batch: each run's own initial state (twr/batch/_runs.py)."""

import numpy as np
import pytest

from mrac_control import twr


def test_each_run_starts_its_reference_model_at_its_own_xm0():
    # two runs of one loop (x_m(0) is a per-run field) on the Python engine
    base = twr.paper_scenario()
    runs = [base.replace(xm0=(0.1, 0.2, 0.3)), base.replace(xm0=(-1.0, 0.0, 2.0))]
    batch = twr.batch.simulate_batch(runs, horizon=0.1, engine="generated")
    assert len(batch.groups) == 1
    rows = [batch.state_labels.index(f"refmodel_xm[{i}]") for i in range(3)]
    np.testing.assert_array_equal(batch.states[:, rows, 0],
                                  [[0.1, 0.2, 0.3], [-1.0, 0.0, 2.0]])


def _per_run_variants(base):
    return [base.replace(posture_a=(0.1 * k, 3.0, 0.2 * k),
                         K1_0=np.eye(2, 3) * (1 + 0.1 * k),
                         xm0=(0.01 * k, 0.0, 0.0), r=(0.0, 0.0, 0.1 * k),
                         name=f"run{k}", horizon=10.0 + k) for k in range(6)]


def test_runs_of_one_design_share_its_check(monkeypatch):
    # six runs differing only in per-run fields: the design (its Lyapunov
    # equation among the rest) is checked and built once, as for one run;
    # each run checks only its own fields
    from mrac_control.twr import scenario as scenario_module
    from mrac_control.twr.batch import _runs
    base = twr.paper_scenario()
    runs = _per_run_variants(base)
    solved = []
    real = scenario_module.lyapunov_matrix
    monkeypatch.setattr(scenario_module, "lyapunov_matrix",
                        lambda *a: solved.append(1) or real(*a))
    timepts = np.linspace(0.0, 0.1, 11)
    monkeypatch.setattr(_runs, "_BUILT", type(_runs._BUILT)())
    _runs.plan_runs(runs[:1], ["mrac"], timepts)
    alone = len(solved)
    assert alone >= 1
    monkeypatch.setattr(_runs, "_BUILT", type(_runs._BUILT)())
    plan = _runs.plan_runs(runs, ["mrac"] * 6, timepts)
    assert len(solved) == 2 * alone
    assert len({id(design) for _, _, design, _ in plan}) == 1
    for (_, _, _, checked), run in zip(plan, runs):
        assert checked.name == run.name
        assert checked.posture_a == run.posture_a
        np.testing.assert_array_equal(checked.K1_0, run.K1_0)
        np.testing.assert_array_equal(checked.xm0, run.xm0)
        np.testing.assert_array_equal(checked.r, run.r)
        assert checked.horizon == run.horizon


def test_each_run_keeps_its_own_table_state_and_name():
    base = twr.paper_scenario()
    runs = _per_run_variants(base)
    batch = twr.batch.simulate_batch(runs, horizon=0.1, engine="generated")
    assert len(batch.groups) == 1
    for k, run in enumerate(runs):
        alone = twr.batch.simulate_batch([run], horizon=0.1,
                                         engine="generated")
        np.testing.assert_array_equal(batch.states[k], alone.states[0])
        np.testing.assert_array_equal(batch.outputs[k], alone.outputs[0])
    # each run's r (its own input row) drives its own K2
    K2 = batch.state_labels.index("mrac_K2[0,2]")
    assert len({batch.states[k, K2, -1] for k in range(6)}) == 6


def test_a_later_call_reuses_the_loop_of_an_equal_design(monkeypatch):
    from mrac_control.twr.batch import _runs
    built = []
    real = _runs.loop_blocks
    monkeypatch.setattr(_runs, "loop_blocks",
                        lambda *a: built.append(a[1]) or real(*a))
    monkeypatch.setattr(_runs, "_BUILT", type(_runs._BUILT)())
    base = twr.paper_scenario()
    timepts = np.linspace(0.0, 0.1, 11)
    first = _runs.plan_runs([base], ["mrac"], timepts)
    again = _runs.plan_runs(_per_run_variants(base), ["mrac"] * 6, timepts)
    assert built == ["mrac"]                      # built once, for both
    assert again[0][2].loop is first[0][2].loop
    np.testing.assert_array_equal(again[3][3].K1_0, np.eye(2, 3) * 1.3)
    # another design field, or another controller, builds its own loop
    _runs.plan_runs([base.replace(gamma_x=2.0)], ["mrac"], timepts)
    _runs.plan_runs([base], ["lqr"], timepts)
    assert built == ["mrac", "mrac", "lqr"]


def test_a_name_registered_again_is_built_anew(monkeypatch):
    from mrac_control.twr.batch import _runs
    from mrac_control.twr.control import registry
    monkeypatch.setattr(_runs, "_BUILT", type(_runs._BUILT)())
    monkeypatch.setattr(registry, "_FACTORIES", dict(registry._FACTORIES))
    monkeypatch.setattr(registry, "CONTROLLERS",
                        __import__("types").MappingProxyType(
                            registry._FACTORIES))
    monkeypatch.setattr(_runs, "CONTROLLERS", registry.CONTROLLERS)
    base = twr.paper_scenario()
    timepts = np.linspace(0.0, 0.1, 11)
    twr.register("runs_test_law", registry.CONTROLLERS["lqr"])
    first = _runs.plan_runs([base], ["runs_test_law"], timepts)
    twr.register("runs_test_law", registry.CONTROLLERS["place"],
                 replace=True)
    second = _runs.plan_runs([base], ["runs_test_law"], timepts)
    assert second[0][2].loop is not first[0][2].loop


@pytest.mark.parametrize("engine", ["compiled", "generated"])
def test_specialise_is_refused_where_no_specialised_module_runs(engine):
    with pytest.raises(ValueError, match="^specialise: only the compiled "
                                         f"integrator .*engine='{engine}'"):
        twr.batch.simulate_batch([twr.paper_scenario()], horizon=0.1,
                                 engine=engine, specialise=True)
