"""One engine vocabulary: every door runs its engines and they agree.

Each door (`mc.simulate`, `twr.simulate`, `simulate_fused`,
`simulate_batch`, the sweep, the uncertainty study) runs the names of
`mc.ENGINES` it lists and refuses any other naming ``engine`` and
listing its own. On the paper's loop (3 s, one loop structure for every
compiled engine, so that numba compiles it once) every door on every
engine gives the reference response (python-control at the same
tolerance) to 100 times the tolerance (measured: 0 on the solve_ivp
engines, 4e-15 on the compiled integrator, which takes the same steps),
and on a run that diverges every door reports the same stop (reason,
signal, bound, time; a velocity ramp's at the time the set-up gives in
closed form).
"""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.kernel.jit import numba_available
from mrac_control.sim.engines import (BATCH_ATOL, BATCH_RTOL, DEFAULT_ATOL,
                                      DEFAULT_RTOL, ENGINES)
from mrac_control.sim.response import SIMULATE_ENGINES
from mrac_control.twr.batch.fused import FUSED_ENGINES
from mrac_control.engine.runners import BATCH_ENGINES
from mrac_control.twr.metrics import tracking_metrics
from mrac_control.twr.simulate import loop_inputs
from mrac_control.twr.studies.uncertainty import (STUDY_ENGINES,
                                                  uncertainty_metrics)

pytestmark = pytest.mark.skipif(not numba_available(),
                                reason="the compiled engines need numba")

PAPER = twr.paper_scenario()
HORIZON = 3.0
TIGHT = {"rtol": 1e-9, "atol": 1e-11}
#: Agreement asked of two engines at TIGHT: 100 times its rtol, relative
#: to each signal's largest magnitude.
AGREE = 100 * TIGHT["rtol"]
FLAG = mc.Guards(on_divergence="flag")
#: The velocity ramp of test_batch_command_bounds (no feedback: zero
#: initial gains, learning rates of 1e-9, robot A on robot B's posture),
#: steeper, so that the command u_a = u_b = 0.1 + 2000 t reaches the
#: default velocity bound 1e3 at t = (1e3 - 0.1) / 2000 s.
SLOPE = 2000.0
RAMP = twr.Scenario(u_b=lambda t: 0.1 + SLOPE * np.asarray(t), r_b=0.0,
                    K1_0=np.zeros((2, 3)), K2_0=np.zeros((2, 3)),
                    gamma_x=1e-9, gamma_r=1e-9, horizon=1.0)
RAMP_STOP = (1e3 - 0.1) / SLOPE


def test_every_name_says_what_it_runs():
    assert set(ENGINES) == {"python", "generated", "compiled",
                            "compiled_dopri", "auto"}
    assert mc.ENGINES is ENGINES
    assert "solve_ivp" in ENGINES["compiled"]
    assert "Dormand-Prince" in ENGINES["compiled_dopri"]
    for door in (SIMULATE_ENGINES, FUSED_ENGINES, BATCH_ENGINES,
                 STUDY_ENGINES):
        assert set(door) <= set(ENGINES)
    assert (DEFAULT_RTOL, DEFAULT_ATOL) == (1e-6, 1e-9)
    assert (BATCH_RTOL, BATCH_ATOL) == (1e-9, 1e-11)


def _mc_simulate(scenario, engine, **options):
    loop, x0 = twr.build_loop(scenario)
    timepts = twr.time_points(scenario, options.pop("horizon"))
    return mc.simulate(loop, timepts, loop_inputs(scenario, loop, timepts),
                       x0, engine=engine, **options)


def _batch(scenario, engine, **options):
    return twr.batch.simulate_batch(scenario, engine=engine,
                                    **options).response(0)


#: door -> (engines, run(scenario, engine, horizon=..., **options)).
DOORS = {
    "mc.simulate": (SIMULATE_ENGINES, _mc_simulate),
    "twr.simulate": (SIMULATE_ENGINES, lambda sc, engine, **options:
                     twr.simulate(sc, engine=engine, **options)),
    "simulate_fused": (FUSED_ENGINES, lambda sc, engine, **options:
                       twr.batch.simulate_fused(sc, engine=engine,
                                                **options)),
    "simulate_batch": (BATCH_ENGINES, _batch),
}
#: The engine 'auto' resolves to on each door (numba is installed).
AUTO = {"simulate_fused": "compiled", "simulate_batch": "compiled_dopri"}
CASES = [(door, engine) for door, (engines, _) in DOORS.items()
         for engine in engines]


@pytest.fixture(scope="module")
def reference():
    return twr.simulate(PAPER, HORIZON, engine="python", **TIGHT)


def assert_agree(got, want, tol=AGREE):
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    scale = np.maximum(np.abs(want).max(axis=-1, keepdims=True), 1e-12)
    np.testing.assert_array_less(np.abs(got - want) / scale, tol)


@pytest.mark.parametrize("door, engine", CASES)
def test_every_door_on_every_engine_gives_the_response(door, engine,
                                                       reference):
    response = DOORS[door][1](PAPER, engine, horizon=HORIZON, **TIGHT)
    assert response.engine == (AUTO[door] if engine == "auto" else engine)
    assert list(response.output_labels) == list(reference.output_labels)
    np.testing.assert_array_equal(response.time, reference.time)
    assert_agree(response.outputs, reference.outputs)
    assert_agree(response.states, reference.states)


@pytest.mark.parametrize("engine", BATCH_ENGINES)
def test_the_sweep_on_every_engine_gives_the_metrics(engine, reference):
    row = twr.sweeps.sweep({"heading_offset": [0.0]}, horizon=HORIZON,
                           engine=engine, **TIGHT).iloc[0]
    want = tracking_metrics(reference)
    for key in ("final_position", "iae_position", "peak_u_a"):
        assert row[key] == pytest.approx(want[key], rel=AGREE), key


@pytest.mark.parametrize("engine", STUDY_ENGINES)
def test_the_uncertainty_study_on_every_engine_gives_the_metrics(engine,
                                                                 reference):
    # the study runs at the doors' default tolerances: twr.simulate's
    # rtol 1e-6 run by run, the batch's 1e-9; their global errors on
    # this loop stay below 1e-5 of the metrics
    row = twr.studies.uncertainty_study(
        ["mrac"], {"nominal": (None, 0.0)}, PAPER, horizon=HORIZON,
        engine=engine).iloc[0]
    out = reference.outputs
    want = uncertainty_metrics(reference.time, out["x_e"], out["y_e"],
                               out["x_e"] * np.nan, out["x_e"] * np.nan)
    assert not row["diverged"]
    for key in ("steady_error", "iae_after"):
        assert row[key] == pytest.approx(want[key], rel=1e-5), key


#: The gain fixture of test_fast_agreement: K1[0,2] of the paper's loop
#: at learning rate 3 passes 3 at about 0.14 s (no closed form: the time
#: is python-control's, each door's within 1e-6 of it).
GAIN = PAPER.replace(gamma_x=3.0)
#: name -> (scenario, guards of twr's doors, guards of mc.simulate, which
#: has no velocity bound of its own: it is given by label, reason,
#: signal, bound).
DIVERGING = {
    "ramp": (RAMP, {}, {"bounds": {"u_a": 1e3}}, ("bound", "u_a", 1e3)),
    "gain": (GAIN, {"gain_bound": 3.0}, {"gain_bound": 3.0},
             ("bound", "mrac_K1[0,2]", 3.0)),
}


@pytest.fixture(scope="module")
def stop_times():
    gain = twr.simulate(GAIN, 1.0, guards=mc.Guards(gain_bound=3.0,
                                                    on_divergence="flag"))
    return {"ramp": RAMP_STOP, "gain": gain.divergence.time}


def check_stop(error, case, stop_times):
    assert isinstance(error, mc.DivergenceError)
    assert (error.reason, error.signal, error.bound) == DIVERGING[case][3]
    assert error.time == pytest.approx(stop_times[case], abs=1e-6)


@pytest.mark.parametrize("case", DIVERGING)
@pytest.mark.parametrize("door, engine", CASES)
def test_every_door_on_every_engine_reports_the_divergence(door, engine,
                                                          case, stop_times):
    scenario, twr_guards, mc_guards, _ = DIVERGING[case]
    guards = mc_guards if door == "mc.simulate" else twr_guards
    response = DOORS[door][1](scenario, engine, horizon=1.0,
                              guards=mc.Guards(on_divergence="flag",
                                               **guards))
    assert response.diverged
    check_stop(response.divergence, case, stop_times)
    assert response.time[-1] <= stop_times[case] + 1e-6
    with pytest.raises(mc.DivergenceError) as raised:
        DOORS[door][1](scenario, engine, horizon=1.0,
                       guards=mc.Guards(**guards))
    check_stop(raised.value, case, stop_times)


@pytest.mark.parametrize("case", DIVERGING)
@pytest.mark.parametrize("engine", BATCH_ENGINES)
def test_the_sweep_reports_the_divergence(engine, case, stop_times):
    scenario, guards, _, (_, signal, bound) = DIVERGING[case]
    row = twr.sweeps.sweep({"heading_offset": [0.0]}, scenario, horizon=1.0,
                           engine=engine, guards=mc.Guards(**guards)).iloc[0]
    assert row["diverged"]
    assert (f"t = {stop_times[case]:.6g}: {signal} reached its bound "
            f"{bound:g}") in row["divergence"]


@pytest.mark.parametrize("engine", STUDY_ENGINES)
def test_the_uncertainty_study_reports_the_divergence(engine):
    row = twr.studies.uncertainty_study(["mrac"], {"nominal": (None, 0.0)},
                                        RAMP, horizon=1.0,
                                        engine=engine).iloc[0]
    assert row["diverged"]


# -- each door refuses what it does not run, naming engine ---------------

REFUSALS = [
    (lambda e: _mc_simulate(PAPER, e, horizon=0.1), "mc.simulate",
     SIMULATE_ENGINES),
    (lambda e: twr.simulate(PAPER, 0.1, engine=e), "twr.simulate",
     SIMULATE_ENGINES),
    (lambda e: twr.batch.simulate_fused(PAPER, 0.1, engine=e),
     "simulate_fused", FUSED_ENGINES),
    (lambda e: twr.batch.fused_loop(PAPER, engine=e), "fused_loop",
     ("auto", "generated", "compiled")),
    (lambda e: twr.batch.simulate_batch(PAPER, 0.1, engine=e),
     "simulate_batch", BATCH_ENGINES),
    (lambda e: twr.sweeps.sweep({"heading_offset": [0.0]}, horizon=0.1,
                                engine=e), "sweep", BATCH_ENGINES),
    (lambda e: twr.sweeps.monte_carlo(1, horizon=0.1, engine=e),
     "monte_carlo", BATCH_ENGINES),
    (lambda e: twr.studies.uncertainty_study(["mrac"], engine=e),
     "uncertainty_study", STUDY_ENGINES),
]


@pytest.mark.parametrize("run, door, supported", REFUSALS,
                         ids=[door for _, door, _ in REFUSALS])
def test_each_door_refuses_an_engine_it_does_not_run(run, door, supported):
    listed = ", ".join(repr(name) for name in supported)
    for engine in [*(set(ENGINES) - set(supported)), "numba", "bullet", 3]:
        with pytest.raises(ValueError, match=rf"^engine: {door} runs one of "
                           rf"{listed}; got {engine!r}"):
            run(engine)


def test_the_compiled_integrator_refuses_another_method():
    with pytest.raises(ValueError, match=r"^method: the compiled integrator "
                       r"\(engine='compiled_dopri'\) runs 'RK45' or "
                       r"'DOP853', got 'LSODA'"):
        twr.batch.simulate_batch(PAPER, 0.1, engine="compiled_dopri",
                                 method="LSODA")
    # 'auto' then takes the compiled right-hand side under solve_ivp
    batch = twr.batch.simulate_batch(PAPER, 0.5, method="LSODA")
    assert batch.engine == ["compiled"]
    rk45 = twr.batch.simulate_batch(PAPER, 0.5, engine="compiled")
    assert batch.nfev[0] != rk45.nfev[0]        # LSODA ran, not RK45
    np.testing.assert_allclose(batch.states[0], rk45.states[0], rtol=1e-5,
                               atol=1e-7)
