"""The paper batch on the compiled DOP853 against the loop run by RK45.

Both integrate the same loop (`twr.build_loop`) at tight tolerances, the
batch with the 8(5,3) pair compiled with the generated right-hand side
(`method='DOP853'`), `twr.simulate` with python-control's
`input_output_response` and scipy's RK45: two independent integrations
whose global errors (about rtol times the states' size, 1e-10 here)
are far below the 1e-7 the check allows. One batch (one numba compile
of the loop with DOP853) serves every test of the file.
"""

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.engine.codegen import LoopCode
from mrac_control.engine.runners import check_method, resolve_engine

HORIZON = 3.0
PAPER = twr.paper_scenario()
RUNS = [PAPER, PAPER.replace(posture_a=(0.5, 1.0, 2.0)),
        PAPER.replace(posture_a=(-1.0, 2.5, -0.5))]
TIGHT = dict(rtol=1e-10, atol=1e-12)


@pytest.fixture(scope="module")
def batch():
    pytest.importorskip("numba")
    # three runs: at most one chunk of the threads, so the serial entry
    # compiles (the threaded one is the same integrate_run)
    return twr.batch.simulate_batch(RUNS, horizon=HORIZON, method="DOP853",
                                    **TIGHT)


@pytest.fixture(scope="module")
def reference():
    """The loop run by RK45 (python-control), tighter still."""
    return [twr.simulate(run, horizon=HORIZON, rtol=1e-11, atol=1e-13)
            for run in RUNS[:2]]


@pytest.mark.numba
def test_auto_runs_dop853_on_the_compiled_integrator(batch):
    assert batch.engine == ["compiled_dopri"] * len(RUNS)
    assert not batch.diverged.any()


@pytest.mark.numba
def test_the_dop853_batch_is_the_loop_run_by_rk45(batch, reference):
    for k, ref in enumerate(reference):
        labels = list(ref.state_labels)
        index = [labels.index(label) for label in batch.state_labels]
        want = ref.states[index]
        np.testing.assert_allclose(ref.time, batch.time, rtol=0, atol=1e-12)
        scale = np.abs(want).max(axis=1, keepdims=True) + 1.0
        error = np.abs(batch.states[k] - want) / scale
        assert error.max() < 1e-7, (k, error.max())


@pytest.mark.numba
def test_the_outputs_come_from_the_dop853_module(batch, reference):
    # the outputs are written by the module that integrated the runs
    # (its outputs_runs), equal to the loop's outputs of the reference
    module = batch.groups[0].code.module(True, method="DOP853")
    assert "_E5" in vars(module)
    ref = reference[1]
    labels = list(ref.output_labels)
    for label in ("x_e", "y_e", "psi_e", "u_a", "r_a"):
        want = ref.outputs[labels.index(label)]
        got = batch.signal(label)[1]
        assert np.abs(got - want).max() < 1e-7 * (1 + np.abs(want).max())


def test_auto_takes_the_compiled_integrator_for_its_methods():
    pytest.importorskip("numba")
    loop, _ = twr.build_loop(PAPER)
    code = LoopCode(loop)
    assert resolve_engine("auto", code, "DOP853") == "compiled_dopri"
    assert resolve_engine("auto", code, "RK45") == "compiled_dopri"
    assert resolve_engine("auto", code, "LSODA") == "compiled"


@pytest.mark.parametrize("method, name", [("LSODA", "LSODA"),
                                          ("Radau", "Radau"),
                                          (None, "DOP853")])
def test_a_method_the_integrator_lacks_is_refused_naming_method(method,
                                                                name):
    if method is None:          # a solver class, even scipy's DOP853
        from scipy.integrate import DOP853 as method
    with pytest.raises(ValueError, match=rf"^method: the compiled integrator "
                                         rf"\(engine='compiled_dopri'\) runs "
                                         rf"'RK45' or 'DOP853', got "
                                         rf"'{name}'"):
        twr.batch.simulate_batch(PAPER, horizon=1.0, method=method,
                                 engine="compiled_dopri")
    assert check_method(method, "compiled") is method
