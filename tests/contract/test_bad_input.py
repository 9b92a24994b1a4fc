"""Bad input everywhere in the public API (issue 4, item 6; issue 12).

One row per distinct bad input: the call, the exception type it must
raise, and the name of the argument its message must mention. The CLI
rows check for a one-line message on stderr and a non-zero exit code.
The cases of issue 12's Why section that are not plain bad input (a
run that winds up, a stiff run, an output path checked before the
simulation) are the tests after the tables.
"""

import re
import warnings

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.blocks import modifications as mods
from mrac_control.twr.metrics import settling_time
from mrac_control.cli import main
from mrac_control.sim.guards import (DivergenceError, default_gain_bound,
                                     guarded_response)
from mrac_control.examples import simulate_rohrs
from mrac_control.examples.rohrs import rohrs_input
from mrac_control.blocks.gain_packing import unpack_gains
from mrac_control.twr.models.wheels import saturate_wheel_speeds, wheel_speeds
from mrac_control.twr.sampled import simulate_sampled

EYE2, EYE3 = np.eye(2), np.eye(3)
PAPER = twr.paper_scenario()


def scenario(**changes):
    """Validate a paper scenario with some fields changed."""
    return lambda: PAPER.replace(**changes).check()


def law(**kwargs):
    return lambda: mc.adaptive_law(EYE2, EYE2, **kwargs)


def _exp_system():
    return ct.nlsys(lambda t, x, u, p: -x, None, inputs=0,
                    states=["x[0]", "law_K1[0,0]"], outputs=2, name="toy")


def guarded(timepts=(0.0, 0.5, 1.0), x0=(1.0, 0.5), **kwargs):
    return lambda: guarded_response(_exp_system(), np.asarray(timepts), 0.0,
                                    np.asarray(x0), **kwargs)


def motor(**kwargs):
    """The issue's DC motor, signals named as create_mrac_iosystem wants."""
    kwargs.setdefault("inputs", ["u[0]"])
    kwargs.setdefault("outputs", ["x[0]", "x[1]"])
    kwargs.setdefault("name", "motor")
    C = kwargs.pop("C", EYE2)
    D = kwargs.pop("D", np.zeros((2, 1)))
    return ct.ss([[0.0, 1.0], [0.0, -1.0]], [[0.0], [16.0]], C, D, **kwargs)


MOTOR_MODEL = ([[0.0, 1.0], [-4.0, -4.0]], [[0.0], [4.0]])


def mrac_loop(plant=None, **kwargs):
    return lambda: mc.create_mrac_iosystem(
        motor() if plant is None else plant,
        mc.reference_model(*MOTOR_MODEL), **kwargs)


def _response_without_gains():
    sys = ct.ss(-1, 1, 1, 0, states=["z"], name="plain")
    return ct.input_output_response(sys, np.linspace(0, 1, 3), 0.0, 1.0)


LIBRARY = [
    # --- layer 1: reference model, Lyapunov matrix, adaptive law -------
    ("ref-Am-not-square", lambda: mc.reference_model(np.ones((2, 3)), EYE2),
     ValueError, "Am"),
    ("ref-Am-not-hurwitz", lambda: mc.reference_model(np.diag([-1.0, 0.5]),
                                                      EYE2), ValueError, "Am"),
    ("ref-Am-nan", lambda: mc.reference_model([[np.nan, 0], [0, -1]], EYE2),
     ValueError, "Am"),
    ("ref-Bm-rows", lambda: mc.reference_model(-EYE2, np.ones((3, 1))),
     ValueError, "Bm"),
    ("lyap-Q-not-pd", lambda: mc.lyapunov_matrix(-EYE2, np.diag([1.0, -1.0])),
     ValueError, "Q"),
    ("lyap-Q-not-symmetric", lambda: mc.lyapunov_matrix(-EYE2, [[1, 1], [0, 1]]),
     ValueError, "Q"),
    ("lyap-Q-inf", lambda: mc.lyapunov_matrix(-EYE2, [[np.inf, 0], [0, 1]]),
     ValueError, "Q"),
    ("law-B-rank-deficient", lambda: mc.adaptive_law([[1, 2], [2, 4]], EYE2),
     ValueError, "B"),
    ("law-B-none", lambda: mc.adaptive_law(None, EYE2), TypeError, "B"),
    ("law-B-text", lambda: mc.adaptive_law("abc", EYE2), TypeError, "B"),
    ("law-P-not-spd", lambda: mc.adaptive_law(EYE2, -EYE2), ValueError, "P"),
    ("law-P-shape", lambda: mc.adaptive_law(EYE2, EYE3), ValueError, "P"),
    ("law-K1_0-shape", law(K1_0=np.ones((3, 2))), ValueError, "K1_0"),
    ("law-gamma_x-negative", law(gamma_x=-1.0), ValueError, "gamma_x"),
    ("law-gamma_r-not-spd", law(K2_0=np.ones((2, 2)),
                                gamma_r=[[1.0, 2.0], [2.0, 1.0]]),
     ValueError, "gamma_r"),
    ("law-unknown-keyword", law(gama_x=1.0), TypeError, "gama_x"),
    # --- robust modifications (issue 4, item 1) ------------------------
    ("mod-unknown-name", law(modification="leak"), TypeError,
     "modification"),
    ("mod-name-not-object", law(modification="sigma"), TypeError,
     "modification"),
    ("mod-wrong-type", law(modification=42), TypeError, "modification"),
    ("mod-sigma-negative", lambda: mc.sigma_modification(-0.1), ValueError,
     "sigma"),
    ("mod-sigma-text", lambda: mc.sigma_modification("big"), TypeError,
     "sigma"),
    ("mod-bound-zero", lambda: mc.projection(0.0), ValueError, "bound"),
    ("mod-epsilon-negative", lambda: mc.projection(5.0, -0.1), ValueError,
     "epsilon"),
    ("mod-width-nan", lambda: mc.dead_zone(np.nan), ValueError, "width"),
    ("mod-removed-keyword", law(modification=mc.sigma_modification(0.1),
                                bound=2.0), TypeError, "bound"),
    ("mod-removed-keyword-alone", law(sigma=0.1), TypeError, "sigma"),
    ("mod-removed-keyword-with-object", law(modification=mods.dead_zone(0.1),
                                            width=0.2), TypeError, "width"),
    ("mod-gains-outside-bound", law(K1_0=5 * EYE2,
                                    modification=mc.projection(1.0)),
     ValueError, "K1_0"),
    ("mod-factory-bound-inf", lambda: mc.projection(np.inf), ValueError,
     "bound"),
    # --- loop construction and helpers ---------------------------------
    ("mrac-plant-type", lambda: mc.create_mrac_iosystem(
        "plant", mc.reference_model(-EYE2, EYE2)), TypeError, "plant"),
    ("mrac-refmodel-type", lambda: mc.create_mrac_iosystem(
        ct.ss(-EYE2, EYE2, EYE2, 0 * EYE2, inputs=["u[0]", "u[1]"],
              outputs=["x[0]", "x[1]"]), "refmodel"), TypeError, "refmodel"),
    ("mrac-law-options-keyword", lambda: mc.create_mrac_iosystem(
        ct.ss(-EYE2, EYE2, EYE2, 0 * EYE2, inputs=["u[0]", "u[1]"],
              outputs=["x[0]", "x[1]"]), mc.reference_model(-EYE2, EYE2),
        law_options={"sigmaa": 1.0}), TypeError, "sigmaa"),
    ("initial-state-unknown-block", lambda: mc.initial_state(
        twr.build_loop(PAPER)[0], {"nosuch": [0.0]}), ValueError, "values"),
    ("unpack-gains-size", lambda: unpack_gains(np.zeros(5), 2, 3, 3),
     ValueError, "state"),
    ("gain-trajectories-no-gains",
     lambda: mc.gain_trajectories(_response_without_gains()), ValueError,
     "response"),
    ("settling-band-zero", lambda: settling_time([0, 1], [1, 0], band=0.0),
     ValueError, "band"),
    ("settling-length-mismatch", lambda: settling_time([0, 1, 2], [1, 0]),
     ValueError, "error"),
    # --- divergence guard (issue 4, item 5) ----------------------------
    ("guard-time-not-increasing", guarded(timepts=(0.0, 1.0, 1.0)),
     ValueError, "timepts"),
    ("guard-time-decreasing", guarded(timepts=(1.0, 0.5)), ValueError,
     "timepts"),
    ("guard-on-divergence", guarded(on_divergence="ignore"), ValueError,
     "on_divergence"),
    ("guard-gain-bound-zero", guarded(gain_bound=0.0), ValueError,
     "gain_bound"),
    ("guard-bounds-unknown-signal", guarded(bounds={"nosuch": 1.0}),
     ValueError, "bounds"),
    ("guard-bounds-negative", guarded(bounds={"x[0]": -1.0}), ValueError,
     "bounds"),
    ("guard-start-outside-bound", guarded(bounds={"x[0]": 0.5}), ValueError,
     "initial_state"),
    ("guard-start-nan", guarded(x0=(np.nan, 0.0)), ValueError,
     "initial_state"),
    ("guard-initial-size", guarded(x0=(1.0, 2.0, 3.0)), ValueError,
     "initial_state"),
    ("guard-ignore-errors", guarded(ignore_errors=True), TypeError,
     "ignore_errors"),
    ("guard-inputs-shape", lambda: guarded_response(
        _exp_system(), [0.0, 0.5, 1.0], np.zeros((1, 2)), [1.0, 0.5]),
     ValueError, "inputs"),
    ("guard-sys-type", lambda: guarded_response(ct.tf(1, [1, 1]), [0, 1]),
     TypeError, "sys"),
    # --- TWR scenario fields -------------------------------------------
    ("scenario-posture-size", scenario(posture_a=(0.0, 1.0)), ValueError,
     "posture_a"),
    ("scenario-posture-inf", scenario(posture_b=(0.0, np.inf, 0.0)),
     ValueError, "posture_b"),
    ("scenario-horizon-negative", scenario(horizon=-1.0), ValueError,
     "horizon"),
    ("scenario-output-spacing-zero", scenario(output_spacing=0.0), ValueError,
     "output_spacing"),
    ("scenario-output-spacing-above-horizon",
     scenario(horizon=1.0, output_spacing=2.0), ValueError, "output_spacing"),
    ("scenario-u_b-nan", scenario(u_b=np.nan), ValueError, "u_b"),
    ("scenario-r_b-text", scenario(r_b="fast"), TypeError, "r_b"),
    ("scenario-Am-not-hurwitz", scenario(Am=np.diag([-1.0, 1.0, -1.0])),
     ValueError, "Am"),
    ("scenario-Q-not-pd", scenario(Q=-EYE3), ValueError, "Q"),
    ("scenario-K2_0-columns", scenario(K2_0=np.ones((2, 2))), ValueError,
     "K2_0"),
    ("scenario-law-options-type", scenario(law_options=["sigma"]), TypeError,
     "law_options"),
    ("scenario-law-options-unknown", scenario(law_options={"leak": 1.0}),
     ValueError, "law_options"),
    ("scenario-law-options-field", scenario(law_options={"K1_0": EYE3}),
     ValueError, "law_options"),
    ("scenario-law-options-sigma", scenario(law_options={
        "modification": "sigma", "sigma": 0.1}), TypeError, "law_options"),
    ("scenario-law-options-name", scenario(law_options={
        "modification": "sigma"}), TypeError, "law_options"),
    # --- TWR simulation and blocks -------------------------------------
    ("simulate-unknown-controller",
     lambda: twr.simulate(PAPER, horizon=0.1, controller="pid"), ValueError,
     "controller"),
    ("simulate-controller-type",
     lambda: twr.simulate(PAPER, horizon=0.1, controller=3.5), TypeError,
     "controller"),
    ("simulate-horizon-negative", lambda: twr.simulate(PAPER, horizon=-1.0),
     ValueError, "horizon"),
    ("simulate-unknown-keyword", lambda: twr.simulate(PAPER, horizon=0.1, tol=1e-3),
     TypeError, "tol"),
    ("simulate-gain-bound-negative",
     lambda: twr.simulate(PAPER, horizon=0.1, guards=mc.Guards(gain_bound=-1.0)),
     ValueError, "gain_bound"),
    ("simulate-guards-type", lambda: twr.simulate(PAPER, horizon=0.1,
                                                 guards={"gain_bound": 1.0}),
     TypeError, "guards"),
    ("simulate-sampled-guards-type", lambda: simulate_sampled(
        PAPER, horizon=0.1, sample_time=0.05, guards="flag"), TypeError, "guards"),
    ("simulate-linear-guards-type", lambda: twr.simulate_linear(
        PAPER, horizon=0.1, guards=1), TypeError, "guards"),
    ("simulate-old-on-divergence", lambda: twr.simulate(
        PAPER, horizon=0.1, on_divergence="flag"), TypeError, "on_divergence"),
    ("unicycle-name", lambda: twr.unicycle("robot a"), ValueError, "robot"),
    ("posture-error-wrap", lambda: twr.posture_error(wrap="yes"), TypeError,
     "wrap"),
    ("linearized-plant-nan", lambda: twr.linearized_plant(np.nan, 0.5),
     ValueError, "u_b"),
    ("tracking-loop-block-type", lambda: twr.tracking_loop(42), TypeError,
     "controller"),
    ("unknown-scenario-name", lambda: twr.get_scenario("spiral"), ValueError,
     "scenario"),
    ("scenario-name-type", lambda: twr.get_scenario(7), TypeError,
     "scenario"),
    # --- baselines -------------------------------------------------------
    ("lqr-Q-not-psd", lambda: twr.lqr_law(2.0, 0.5, Q=-EYE3), ValueError,
     "Q"),
    ("place-poles-unstable", lambda: twr.place_law(2.0, 0.5, [-1, -2, 3]),
     ValueError, "poles"),
    ("place-poles-count", lambda: twr.place_law(2.0, 0.5, [-1, -2]),
     ValueError, "poles"),
    # --- realistic robot (issue 4, item 3) ------------------------------
    ("robot-wheel-radius-zero",
     lambda: twr.RobotOptions(wheel_radius=0.0).check(), ValueError,
     "wheel_radius"),
    ("robot-track-width-negative",
     lambda: twr.RobotOptions(track_width=-0.4).check(), ValueError,
     "track_width"),
    ("robot-max-wheel-speed-zero",
     lambda: twr.RobotOptions(max_wheel_speed=0.0).check(), ValueError,
     "max_wheel_speed"),
    ("robot-time-constant-zero",
     lambda: twr.RobotOptions(time_constant=0.0).check(), ValueError,
     "time_constant"),
    ("robot-time-constant-pair-negative",
     lambda: twr.RobotOptions(time_constant=(0.1, -0.2)).check(), ValueError,
     "time_constant"),
    ("robot-slip-zero", lambda: twr.RobotOptions(slip=0.0).check(),
     ValueError, "slip"),
    ("robot-noise-negative",
     lambda: twr.RobotOptions(noise_std=-0.1).check(), ValueError,
     "noise_std"),
    ("robot-noise-seed", lambda: twr.RobotOptions(noise_seed=-1).check(),
     TypeError, "noise_seed"),
    ("robot-saturation-mode",
     lambda: twr.RobotOptions(saturation="soft").check(), ValueError,
     "saturation"),
    ("wheel-speeds-radius", lambda: wheel_speeds(1.0, 0.0, 0.0, 0.4),
     ValueError, "wheel_radius"),
    ("saturate-mode", lambda: saturate_wheel_speeds(1.0, 1.0, 5.0,
                                                        mode="soft"),
     ValueError, "mode"),
    # --- earth-fixed trajectories (issue 4, item 4) ---------------------
    ("waypoints-repeated", lambda: twr.waypoint_path([(0, 0), (1, 0), (1, 0),
                                                      (2, 1)]),
     ValueError, "points"),
    ("waypoints-too-few", lambda: twr.waypoint_path([(0, 0)]), ValueError,
     "points"),
    ("waypoint-times-not-increasing",
     lambda: twr.waypoint_path([(0, 0), (1, 0), (2, 1)], times=[0, 2, 1]),
     ValueError, "times"),
    ("waypoints-closed-type",
     lambda: twr.waypoint_path([(0, 0), (1, 0), (2, 1)], closed="yes"),
     TypeError, "closed"),
    ("circle-radius-zero", lambda: twr.circle(radius=0.0), ValueError,
     "radius"),
    ("line-speed-negative", lambda: twr.straight_line(speed=-1.0),
     ValueError, "speed"),
    ("figure-eight-period", lambda: twr.figure_eight(period=0.0), ValueError,
     "period"),
    ("feasibility-trajectory-type", lambda: twr.check_feasibility(42),
     TypeError, "trajectory"),
    ("feasibility-max-speed", lambda: twr.check_feasibility(
        twr.circle(), max_speed=-1.0), ValueError, "max_speed"),
    ("trajectory-scenario-type", lambda: twr.trajectory_scenario("circle"),
     TypeError, "trajectory"),
    ("robot-initial-velocity-above-limit", lambda: twr.RobotOptions(
        max_wheel_speed=1.0, time_constant=0.1,
        initial_velocity=(5.0, 0.0)).check(), ValueError,
     "initial_velocity"),
    ("saturate-limit-negative",
     lambda: saturate_wheel_speeds(1.0, 1.0, -5.0), ValueError,
     "max_wheel_speed"),
    ("scenario-robot-type", scenario(robot="fast"), TypeError, "robot"),
    ("noise-std-negative", lambda: twr.NoiseSignal((-1.0, 0.0, 0.0), 0.1, 0),
     ValueError, "std"),
    ("noise-spacing-zero", lambda: twr.NoiseSignal((0.1, 0.0, 0.0), 0.0, 0),
     ValueError, "spacing"),
    ("trajectory-scenario-field", lambda: twr.trajectory_scenario(
        twr.circle(), u_b=3.0), TypeError, "u_b"),
    ("kanayama-gain-negative", lambda: twr.kanayama_law(Kx=-1.0), ValueError,
     "Kx"),
    # --- batch engine and sweeps ----------------------------------------
    ("sweep-unknown-parameter", lambda: twr.sweeps.sweep({"nosuch": [1, 2]}, horizon=1.0),
     ValueError, "grid"),
    ("sweep-empty-grid", lambda: twr.sweeps.sweep({}, horizon=1.0), ValueError, "grid"),
    ("monte-carlo-n-zero", lambda: twr.sweeps.monte_carlo(0, horizon=1.0), ValueError,
     "n"),
    ("monte-carlo-range-reversed", lambda: twr.sweeps.monte_carlo(
        2, ranges={"x_a": (1.0, 0.0)}, horizon=1.0), ValueError, "ranges"),
    ("batch-unknown-engine", lambda: twr.batch.simulate_batch(
        [PAPER], horizon=1.0, engine="gpu"), ValueError, "engine"),
    ("variant-Q-scale-negative", lambda: twr.sweeps.scenario_variant(
        PAPER, Q_scale=-1.0), ValueError, "Q_scale"),
    ("batch-max-steps-zero", lambda: twr.batch.simulate_batch(
        [PAPER], horizon=1.0, guards=mc.Guards(max_steps=0)), ValueError,
     "max_steps"),
    ("batch-guards-type", lambda: twr.batch.simulate_batch(
        [PAPER], horizon=1.0, guards={"max_steps": 10}), TypeError, "guards"),
    ("batch-old-gain-bound", lambda: twr.batch.simulate_batch(
        [PAPER], horizon=1.0, gain_bound=3.0), TypeError, "gain_bound"),
    ("fused-max-wall-time-direct", lambda: twr.batch.simulate_fused(
        PAPER, horizon=1.0, guards=mc.Guards(max_wall_time=5.0)), ValueError,
     "guards"),
    ("sweep-max-wall-time", lambda: twr.sweeps.sweep(
        {"heading_offset": [0.0]}, horizon=1.0,
        guards=mc.Guards(max_wall_time=5.0)), ValueError, "guards"),
    ("sweep-old-max-steps", lambda: twr.sweeps.sweep(
        {"heading_offset": [0.0]}, horizon=1.0, max_steps=10), TypeError,
     "max_steps"),
    ("monte-carlo-guards-type", lambda: twr.sweeps.monte_carlo(
        2, horizon=1.0, guards="flag"), TypeError, "guards"),
    ("rohrs-old-y-bound", lambda: simulate_rohrs(1.0, y_bound=None),
     TypeError, "y_bound"),
    ("fused-engine-unknown", lambda: twr.batch.simulate_fused(
        PAPER, horizon=1.0, engine="odeint"), ValueError, "engine"),
    # --- Rohrs example ---------------------------------------------------
    ("rohrs-horizon-zero", lambda: simulate_rohrs(0.0), ValueError,
     "horizon"),
    ("rohrs-output-spacing-above-horizon",
     lambda: simulate_rohrs(1.0, output_spacing=2.0), ValueError,
     "output_spacing"),
    ("rohrs-modification", lambda: simulate_rohrs(1.0, "sigmaa"), TypeError,
     "modification"),
    ("rohrs-reference-type", lambda: rohrs_input(reference=3.0), TypeError,
     "reference"),
    # --- issue 12: state feedback needs the state ------------------------
    ("mrac-C-not-identity", mrac_loop(motor(C=np.diag([2.0, 1.0]))),
     ValueError, "plant"),
    ("mrac-D-nonzero", mrac_loop(motor(D=[[1.0], [0.0]])), ValueError,
     "plant"),
    ("mrac-plant-named-refmodel", mrac_loop(motor(name="refmodel")),
     ValueError, "plant"),
    ("mrac-plant-named-mrac", mrac_loop(motor(name="mrac")), ValueError,
     "plant"),
    ("mrac-discrete-plant", mrac_loop(ct.sample_system(motor(), 0.1)),
     ValueError, "plant"),
    ("mrac-default-names-unmapped", mrac_loop(ct.ss(
        [[0.0, 1.0], [0.0, -1.0]], [[0.0], [16.0]], EYE2, 0)), ValueError,
     "plant"),
    ("mrac-state-signals-unknown", mrac_loop(state_signals=["x[0]", "q"]),
     ValueError, "state_signals"),
    ("mrac-input-signals-unknown", mrac_loop(input_signals=["v"]),
     ValueError, "input_signals"),
    ("mrac-unknown-keyword", mrac_loop(gama=2.0), TypeError, "gama"),
    ("mrac-dt-keyword", mrac_loop(dt=0.01), ValueError, "dt"),
    ("mrac-law-name-clash", mrac_loop(law_name="refmodel"), ValueError,
     "refmodel"),
    ("initial-state-values-type", lambda: mc.initial_state(
        twr.build_loop(PAPER)[0], [0.0]), TypeError, "values"),
    ("simulate-sys-type", lambda: mc.simulate(
        ct.tf(1, [1, 1]), [0.0, 1.0]), TypeError, "sys"),
    # --- issue 12: validated where the value enters ----------------------
    ("robot-wheel-radius-at-creation",
     lambda: twr.RobotOptions(wheel_radius=-1), ValueError, "wheel_radius"),
    ("robot-saturation-at-creation",
     lambda: twr.RobotOptions(saturation=["clip"]), ValueError,
     "saturation"),
    ("scenario-horizon-at-creation", lambda: twr.Scenario(horizon=-1.0),
     ValueError, "horizon"),
    ("scenario-field-name-type", lambda: twr.Scenario(name=3), TypeError,
     "name"),
    ("scenario-replace-checks", lambda: PAPER.replace(K1_0=np.ones((3, 3))),
     ValueError, "K1_0"),
    ("simulate-rtol-negative", lambda: twr.simulate(PAPER, horizon=0.1, rtol=-1.0),
     ValueError, "rtol"),
    ("simulate-rtol-one", lambda: twr.simulate(PAPER, horizon=0.1, rtol=1.0),
     ValueError, "rtol"),
    ("simulate-atol-nan", lambda: twr.simulate(PAPER, horizon=0.1, atol=np.nan),
     ValueError, "atol"),
    ("simulate-max-step-zero",
     lambda: twr.simulate(PAPER, horizon=0.1, max_step=0.0), ValueError,
     "max_step"),
    ("simulate-method-unknown",
     lambda: twr.simulate(PAPER, horizon=0.1, method="RK46"), ValueError,
     "method"),
    ("simulate-method-type", lambda: twr.simulate(PAPER, horizon=0.1, method=45),
     TypeError, "method"),
    ("simulate-horizon-below-output-spacing",
     lambda: twr.simulate(PAPER, horizon=0.001), ValueError, "horizon"),
    ("simulate-scenario-type", lambda: twr.simulate("paper"), TypeError,
     "scenario"),
    ("simulate-velocity-bound-zero",
     lambda: twr.simulate(PAPER, horizon=0.1, velocity_bound=0.0), ValueError,
     "velocity_bound"),
    ("simulate-windup-factor-text",
     lambda: twr.simulate(PAPER, horizon=0.1, windup_factor="big"), ValueError,
     "windup_factor"),
    ("simulate-max-steps-float",
     lambda: twr.simulate(PAPER, horizon=0.1, guards=mc.Guards(max_steps=1.5)),
     TypeError, "max_steps"),
    ("simulate-linear-method", lambda: twr.simulate_linear(
        PAPER, horizon=0.1, method="Euler"), ValueError, "method"),
    ("guard-unknown-keyword", guarded(solve_ivp_metod="LSODA"), TypeError,
     "solve_ivp_metod"),
    ("guard-max-wall-time-negative", guarded(max_wall_time=-1.0),
     ValueError, "max_wall_time"),
    ("default-gain-bound-factor", lambda: default_gain_bound(
        [1.0], factor=0.0), ValueError, "factor"),
    ("default-gain-bound-nan", lambda: default_gain_bound(
        [np.nan]), ValueError, "initial_gains"),
    # --- issue 12: sweeps -------------------------------------------------
    ("sweep-checkpoint-type", lambda: twr.sweeps.sweep({"dx_a": [0.0]}, horizon=0.5,
                                                 checkpoint=3), TypeError,
     "checkpoint"),
    ("sweep-checkpoint-directory", lambda: twr.sweeps.sweep(
        {"dx_a": [0.0]}, horizon=0.5, checkpoint="."), ValueError, "checkpoint"),
]


def _names_argument(message, name):
    return re.search(rf"(^|[^\w]){re.escape(name)}([^\w]|$)", message)


@pytest.mark.parametrize("call, error, name",
                         [case[1:] for case in LIBRARY],
                         ids=[case[0] for case in LIBRARY])
def test_bad_input_raises_naming_the_argument(call, error, name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(error) as info:
            call()
    message = str(info.value)
    assert _names_argument(message, name), message


CLI = [
    ("cli-unknown-command", ["fly"], "COMMAND"),
    ("cli-no-command", [], "COMMAND"),
    ("cli-paper-horizon-negative", ["paper", "--horizon", "-1"], "--horizon"),
    ("cli-paper-horizon-text", ["paper", "--horizon", "long"], "--horizon"),
    ("cli-paper-horizon-nan", ["paper", "--horizon", "nan"], "--horizon"),
    ("cli-paper-unknown-option", ["paper", "--fast"], "--fast"),
    ("cli-compare-unknown-scenario", ["compare", "--scenario", "spiral"],
     "--scenario"),
    ("cli-compare-unknown-controller", ["compare", "--controller", "pid"],
     "--controller"),
    ("cli-sweep-missing-n", ["sweep"], "--n"),
    ("cli-sweep-n-zero", ["sweep", "--n", "0"], "--n"),
    ("cli-sweep-seed-negative", ["sweep", "--n", "3", "--seed", "-2"],
     "--seed"),
    # issue 12, item 5: the horizon and --out are checked first
    ("cli-paper-horizon-below-spacing", ["paper", "--horizon", "0.001"], "--horizon"),
    ("cli-compare-horizon-below-spacing", ["compare", "--horizon", "0.001"], "--horizon"),
    ("cli-paper-out-proc", ["paper", "--out", "/proc/mrac"], "--out"),
    ("cli-paper-out-sys", ["paper", "--out", "/sys/mrac"], "--out"),
    ("cli-paper-out-dev", ["paper", "--out", "/dev/null"], "--out"),
    ("cli-compare-out-dev", ["compare", "--out", "/dev"], "--out"),
    ("cli-paper-out-file", ["paper", "--out", __file__], "--out"),
    ("cli-compare-out-file", ["compare", "--out", __file__], "--out"),
    ("cli-paper-out-below-file", ["paper", "--out", __file__ + "/figs"],
     "--out"),
]


@pytest.mark.parametrize("argv, name", [case[1:] for case in CLI],
                         ids=[case[0] for case in CLI])
def test_bad_cli_arguments_exit_with_one_line(argv, name, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code not in (0, None)
    assert len(err.splitlines()) == 1, err
    assert name in err, err


def test_the_table_is_large_and_its_rows_distinct():
    ids = [case[0] for case in LIBRARY] + [case[0] for case in CLI]
    assert len(ids) == len(set(ids))
    assert len(ids) >= 160


# --- issue 12, Why: outcomes that are not plain bad input ---------------

def test_saturation_windup_is_detected_and_named():
    # RobotOptions(max_wheel_speed=1): the law winds up (K1 passes 1,000,
    # u_a 4,450 m/s over 30 s with the guards off). The wheels deliver at
    # most R w = 0.1 m/s but the start commands |u_a(0)| = 1 m/s, so the
    # default windup bound on u_a is 10 times the larger, 10 m/s; the run
    # stops there, long before the gain bound.
    scenario = PAPER.replace(robot=twr.RobotOptions(max_wheel_speed=1.0))
    with pytest.raises(DivergenceError) as info:
        twr.simulate(scenario)
    err = info.value
    assert err.reason == "windup" and err.signal == "u_a"
    assert abs(err.value) == pytest.approx(10.0, rel=1e-6)
    assert str(err).startswith(f"saturation windup at t = {err.time:.6g}")
    assert "max_wheel_speed = 1 rad/s" in str(err)
    flagged = twr.simulate(scenario, guards=mc.Guards(on_divergence="flag"))
    assert flagged.diverged and flagged.divergence.reason == "windup"
    assert flagged.time[-1] <= err.time


def test_a_huge_learning_rate_on_the_robot_is_reported_at_once():
    # gamma = 1e6 took 21.8 s and reported nothing: the default gain
    # bound (100 times the largest initial gain, 1) ends it at once
    # (the run's time, not the wall clock: err.time shows where it stopped)
    with pytest.raises(DivergenceError) as info:
        twr.simulate(PAPER.replace(gamma_x=1e6, gamma_r=1e6))
    err = info.value
    assert err.reason == "bound" and err.bound == 100.0
    assert re.match(r"mrac_K[12]\[\d,\d\]$", err.signal)
    assert err.time < 0.01


def test_a_stiff_dc_motor_loop_stops_on_its_step_budget():
    # gamma = 1e9 on the DC motor ran for minutes (118 s) and said
    # diverged=False; the default step budget stops it within seconds
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        law, loop = mc.create_mrac_iosystem(
            motor(), mc.reference_model(*MOTOR_MODEL), gamma_x=1e9,
            gamma_r=1e9)
    resp = mc.simulate(loop, np.linspace(0, 10, 1001), 1.0,
                       guards=mc.Guards(gain_bound=None, max_steps=2000,
                                        on_divergence="flag"))
    err = resp.divergence
    assert resp.diverged and err.reason == "steps"
    assert "2000 solver steps" in str(err) and "stiff" in str(err)
    assert err.signal in loop.state_labels
    assert 0 < err.time < 10.0


def test_a_wall_clock_budget_also_stops_a_stiff_run():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        law, loop = mc.create_mrac_iosystem(
            motor(), mc.reference_model(*MOTOR_MODEL), gamma_x=1e9,
            gamma_r=1e9)
    resp = mc.simulate(loop, np.linspace(0, 10, 1001), 1.0,
                       guards=mc.Guards(gain_bound=None, max_steps=None,
                                        max_wall_time=0.5,
                                        on_divergence="flag"))
    # the run would take minutes; where it stopped is the evidence, not the
    # wall clock (machines are shared)
    assert resp.divergence.reason == "wall_time"
    assert resp.time[-1] < 10.0
    assert "0.5 s of wall-clock time" in str(resp.divergence)


@pytest.mark.parametrize("argv", [
    ["paper", "--out", __file__], ["compare", "--out", __file__],
    ["paper", "--out", "/proc/mrac"], ["compare", "--out", "/dev/null"],
    ["paper", "--horizon", "0.001"]])
def test_cli_checks_before_any_simulation(argv, monkeypatch, capsys):
    # the subcommands import what they run when they run it
    from mrac_control.twr.studies import comparison

    def no_run(*args, **kwargs):
        raise AssertionError("simulated before checking the arguments")

    monkeypatch.setattr(twr, "simulate", no_run)
    monkeypatch.setattr(comparison, "run_comparison", no_run)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("mrac-twr ")


def test_cli_json_writes_no_figures_without_out(tmp_path, monkeypatch,
                                                capsys):
    import json
    monkeypatch.chdir(tmp_path)
    assert main(["paper", "--horizon", "0.5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["figures"] == []
    assert list(tmp_path.iterdir()) == []


def test_unwritable_out_directory_is_refused(tmp_path, capsys):
    import os
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    if os.access(locked, os.W_OK):
        pytest.skip("running with permissions that ignore the mode")
    assert main(["paper", "--out", str(locked / "figs")]) == 2
    assert "not writable" in capsys.readouterr().err
