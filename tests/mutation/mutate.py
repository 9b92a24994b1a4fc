"""Mutation check: plant one realistic bug at a time, run its tests.

Not collected by pytest (the file name has no ``test_`` prefix). Each
mutant of `MUTANTS` is one small change to the package (a flipped sign,
a coefficient times 1.01, mean in place of RMS, an off-by-one, a dropped
term) and the test files that should catch it. For each mutant the
script writes the changed file into a scratch copy of the repository
(the files ``git ls-files`` lists), runs ``python -m pytest -x -q`` on
its test files there, and restores the file:

- ``caught``: the tests failed (or errored, or timed out: reported so);
- ``survived``: they passed -- a test is missing, or the change is
  equivalent (`EQUIVALENT` says why for the known ones).

Run from the repository root with the package's venv active::

    python tests/mutation/mutate.py                 # every mutant
    python tests/mutation/mutate.py --before        # without issue 13's tests
    python tests/mutation/mutate.py --survivors-of tests/mutation/results-before.json
    python tests/mutation/mutate.py --only NAME ... # some mutants
    python tests/mutation/mutate.py --list          # the table, no run

One mutant at a time, each with only its own test files (the machine is
shared). A mutant whose original text is not found exactly once in its
file stops the run before anything is simulated: the table must follow
the code. Results go to ``tests/mutation/results[-before].json``.
"""

import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time
from typing import NamedTuple

ROOT = pathlib.Path(__file__).resolve().parents[2]
#: Test files issue 13 added; ``--before`` leaves them out.
NEW_TESTS = ("tests/contract/test_value_checks.py", "tests/contract/test_keywords.py",
             "tests/contract/test_docstrings.py", "tests/contract/test_mutation_survivors.py")


class Mutant(NamedTuple):
    """One planted change: `old` becomes `new` in `path`."""

    name: str
    path: str
    old: str
    new: str
    tests: tuple


def _test_file(name):
    """The path of test file `name` (in its package's folder of tests/)."""
    found = sorted((ROOT / "tests").rglob(f"{name}.py"))
    return str(found[0].relative_to(ROOT)) if found else f"tests/{name}.py"


def m(name, path, old, new, *tests):
    return Mutant(name, "mrac_control/" + path, old, new,
                  tuple(_test_file(t) for t in tests))


MUTANTS = [
    # --- the adaptive law's kernel -------------------------------------
    m("law-output-sign", "kernel/law_equations.py",
      "        y[j] = -acc\n        if q:",
      "        y[j] = acc\n        if q:", "test_adaptive_law"),
    m("law-error-sign", "kernel/law_equations.py",
      "e[i] = u[i] - u[n + i]", "e[i] = u[n + i] - u[i]",
      "test_adaptive_law"),
    m("law-reference-sign", "kernel/law_equations.py",
      "phibar[n + k] = -u[2 * n + k]", "phibar[n + k] = u[2 * n + k]",
      "test_adaptive_law", "test_state_feedback"),
    m("sigma-leak-sign", "kernel/law_equations.py",
      "out[gain_index(j, c, n, m, p)] -= leak * acc",
      "out[gain_index(j, c, n, m, p)] += leak * acc", "test_modifications"),
    m("e-mod-norm-squared", "kernel/law_equations.py",
      "leak = p1 * math.sqrt(norm)", "leak = p1 * norm",
      "test_modifications"),
    m("dead-zone-hard", "kernel/law_equations.py",
      "mu = 0.0 if size <= p1 else 1.0 - p1 / size",
      "mu = 0.0 if size <= p1 else 1.0", "test_modifications"),
    m("projection-threshold-1.01", "kernel/law_equations.py",
      "f = ((1.0 + eps) * norm2 - bound2) / (eps * bound2)",
      "f = ((1.0 + eps) * norm2 - 1.01 * bound2) / (eps * bound2)",
      "test_modifications"),
    m("rbf-width-1.01", "kernel/law_equations.py",
      "phi[k] = math.exp(-d2 * scale)", "phi[k] = math.exp(-d2 * scale * 1.01)",
      "test_features"),
    m("adapt-switch-dropped", "kernel/law_equations.py",
      "            dx[k] *= on\n\n\n@jitable\ndef law_output",
      "            dx[k] *= 1.0\n\n\n@jitable\ndef law_output",
      "test_features"),
    m("concurrent-stack-sign", "blocks/concurrent.py",
      "rate = (-gain * on) * ((err.T @ Phi) @ gamma)",
      "rate = (gain * on) * ((err.T @ Phi) @ gamma)", "test_concurrent"),
    m("mit-rule-theta2-sign", "blocks/mit_rule.py",
      "dx[3] = gamma * sign_b * yf * e / norm",
      "dx[3] = -gamma * sign_b * yf * e / norm", "test_mit_rule"),
    m("indirect-predictor-term", "blocks/indirect.py",
      "xhdot = Am @ (xh - xp) + Ah @ xp + Bh @ uc",
      "xhdot = Am @ (xh - xp) + Ah @ xp", "test_indirect"),
    m("l1-error-sign", "blocks/l1.py",
      "s = -(B.T @ (P @ (xh - xs)))", "s = (B.T @ (P @ (xh - xs)))",
      "test_l1"),
    # --- layer 1 design and analysis -----------------------------------
    m("lyapunov-transpose", "blocks/refmodel.py",
      "    P = ct.lyap(Am.T, Q)", "    P = ct.lyap(Am, Q)",
      "test_refmodel", "test_refmodel_analysis"),
    m("matching-sign", "design/matching.py",
      "K1 = np.linalg.lstsq(B, A - Am, rcond=None)[0]",
      "K1 = np.linalg.lstsq(B, Am - A, rcond=None)[0]", "test_matching"),
    m("decay-rate-lambda-min", "design/report.py",
      "alpha = float(np.linalg.eigvalsh(Q).min() / P_eig.max())",
      "alpha = float(np.linalg.eigvalsh(Q).min() / P_eig.min())",
      "test_refmodel_analysis"),
    m("error-bound-exponent-1.01", "design/report.py",
      "* np.exp(-self.decay_rate * t / 2))",
      "* np.exp(-self.decay_rate * t / 2.02))",
      "test_refmodel_analysis", "test_value_checks"),
    m("error-bound-no-sqrt", "design/report.py",
      "return (np.sqrt(self.condition_number) * e0_norm",
      "return (self.condition_number * e0_norm",
      "test_refmodel_analysis", "test_mutation_survivors"),
    m("gain-bound-floor-dropped", "sim/guards.py",
      "return factor * max(floor, largest)", "return factor * largest",
      "test_divergence", "test_mutation_survivors"),
    m("discrete-euler-half-step", "blocks/discrete.py",
      "return gains + Ts * rate(t, gains, signals, params)",
      "return gains + 0.5 * Ts * rate(t, gains, signals, params)",
      "test_discrete"),
    # --- the robot and its loop ----------------------------------------
    m("command-sign", "twr/control/command.py",
      "y[0] = u[0] - u[2]", "y[0] = u[0] + u[2]", "test_twr_loop"),
    m("unicycle-sin-cos", "twr/models/kinematics.py",
      "dx[1] = speed * math.sin(heading)", "dx[1] = speed * math.cos(heading)",
      "test_twr_models", "test_kinematics"),
    m("body-frame-sign", "twr/models/posture.py",
      "return c * dx + s * dy, -s * dx + c * dy, pb - pa",
      "return c * dx - s * dy, -s * dx + c * dy, pb - pa",
      "test_twr_models"),
    m("error-dynamics-coupling-dropped", "twr/models/posture.py",
      "dx[0] = u[1] * x[1] + u[2] * np.cos(x[2]) - u[0]",
      "dx[0] = u[2] * np.cos(x[2]) - u[0]", "test_twr_models"),
    m("wrap-boundary", "twr/models/posture.py",
      "return w + 2 * np.pi * (w == -np.pi)", "return w",
      "test_twr_models", "test_trajectories"),
    m("heading-error-rounded", "twr/models/posture.py",
      "    if -np.pi < difference <= np.pi:\n        return difference\n", "",
      "test_wrapped_headings"),
    m("digital-error-unwrapped", "twr/sampled.py",
      'posture_error(wrap, name="measured_error"',
      'posture_error(False, name="measured_error"', "test_wrapped_headings"),
    m("linearized-plant-sign", "twr/models/posture.py",
      "A = np.array([[0.0, r_a, 0.0], [-r_a, 0.0, u_b], [0.0, 0.0, 0.0]])",
      "A = np.array([[0.0, r_a, 0.0], [r_a, 0.0, u_b], [0.0, 0.0, 0.0]])",
      "test_twr_models", "test_matching"),
    m("wheel-track-half", "twr/models/wheels.py",
      "return 0.5 * R * (w_R + w_L), R * (w_R - w_L) / b",
      "return 0.5 * R * (w_R + w_L), R * (w_R - w_L) / (2 * b)",
      "test_robot"),
    m("scale-one-wheel", "twr/models/wheels.py",
      "factor = np.maximum(1.0, np.maximum(np.abs(w_R), np.abs(w_L)) / limit)",
      "factor = np.maximum(1.0, np.abs(w_R) / limit)",
      "test_robot", "test_value_checks"),
    m("robot-ignores-scale-mode", "twr/models/robot.py",
      "w_R, w_L = saturated_pair(w_R, w_L, limit,\n"
      "                                  _static(theta, _L.saturation))",
      "w_R, w_L = saturated_pair(w_R, w_L, limit, 0)",
      "test_robot", "test_value_checks"),
    m("lag-rate-1.01", "twr/models/robot.py",
      "dx[3] = theta[_L.lag_rate_u] * (u_s - x[3])",
      "dx[3] = theta[_L.lag_rate_u] * (u_s - 1.01 * x[3])", "test_robot"),
    m("lag-output-without-slip", "twr/models/robot.py",
      "y[6], y[7] = _true_velocities(t, x, theta, u_s, r_s)",
      "y[6], y[7] = (x[3], x[4]) if theta[_L.lag] != 0.0 else "
      "_true_velocities(t, x, theta, u_s, r_s)",
      "test_robot", "test_robot_schedule", "test_value_checks"),
    m("slip-wrong-channel", "twr/models/schedule.py",
      "return table[seg, 1] * u, table[seg, 2] * r + table[seg, 5]",
      "return table[seg, 1] * u, table[seg, 1] * r + table[seg, 5]",
      "test_robot"),
    m("schedule-last-change-dropped", "twr/models/schedule.py",
      "    for k in range(1, count):", "    for k in range(1, count - 1):",
      "test_robot_schedule"),
    m("radius-error-one-wheel", "twr/models/schedule.py",
      "u, r = body_pair(rho_R * w_R, rho_L * w_L, R, b)",
      "u, r = body_pair(rho_R * w_R, rho_R * w_L, R, b)",
      "test_robot_schedule"),
    m("noise-linear-slope", "twr/models/noise.py",
      "return (y1 - y0) / spacing * s + y0", "return (y1 - y0) * s + y0",
      "test_noise"),
    m("yaw-rate-not-squared", "twr/trajectories.py",
      "return (vel[0] * acc[1] - vel[1] * acc[0]) / speed2",
      "return (vel[0] * acc[1] - vel[1] * acc[0]) / np.sqrt(speed2)",
      "test_trajectories"),
    m("deficit-sign", "twr/control/antiwindup.py",
      "y[1] = u[1] - r_s", "y[1] = r_s - u[1]", "test_antiwindup"),
    # --- baselines ------------------------------------------------------
    m("kanayama-small-angle", "twr/control/baselines.py",
      "-u_b * (Ky * y_e + Ktheta * np.sin(psi_e)))",
      "-u_b * (Ky * y_e + Ktheta * psi_e))",
      "test_baselines", "test_kanayama"),
    m("state-feedback-sign", "twr/control/baselines.py",
      "        y[j] = -acc\n\n\n_STATE_FEEDBACK",
      "        y[j] = acc\n\n\n_STATE_FEEDBACK", "test_baselines"),
    m("lqi-integral-transpose", "twr/control/integral.py",
      "acc += Ki[j, i] * x[i]",
      "acc += Ki[i, j] * x[i]", "test_adaptation_controllers"),
    m("kanayama-i-speed-once", "twr/control/integral.py",
      "y[1] = u_2 - u[3] * u[3] * theta[_K.Kiy] * x[1]",
      "y[1] = u_2 - u[3] * theta[_K.Kiy] * x[1]",
      "test_adaptation_controllers", "test_kanayama"),
    m("place-poles-real-part", "twr/control/baselines.py",
      "        poles = np.linalg.eigvals(scenario.Am)",
      "        poles = np.linalg.eigvals(scenario.Am).real",
      "test_baselines", "test_value_checks"),
    # --- analysis ---------------------------------------------------------
    m("rms-is-mean", "twr/metrics/tracking.py",
      '"rms_position": float(np.sqrt(ise / tau[-1])),',
      '"rms_position": float(trapezoid(dist, time) / tau[-1]),',
      "test_metrics"),
    m("heading-metric-unwrapped", "twr/metrics/tracking.py",
      "head = np.abs(wrap_angle(psi_e))", "head = np.abs(psi_e)",
      "test_metrics"),
    m("settling-off-by-one", "twr/metrics/tracking.py",
      "return float(time[last + 1])", "return float(time[last])",
      "test_metrics"),
    m("true-rms-is-mean", "twr/metrics/true_error.py",
      '"rms": float(np.sqrt(np.mean(d ** 2)))', '"rms": float(np.mean(d))',
      "test_realistic_tracking", "test_long_horizon", "test_value_checks"),
    m("true-window-boundary", "twr/metrics/true_error.py",
      "sel = time >= after", "sel = time > after",
      "test_realistic_tracking", "test_long_horizon", "test_value_checks"),
    m("true-error-measured-robot", "twr/metrics/true_error.py",
      'return np.hypot(signal(response, "x_b") - _true(response, "x"),',
      'return np.hypot(signal(response, "x_b") - signal(response, "x_a"),',
      "test_robot", "test_antiwindup", "test_value_checks"),
    m("summary-heading-off-by-one", "twr/metrics/summary.py",
      '"final_heading_error": float(head[-1]),',
      '"final_heading_error": float(head[-2]),',
      "test_analysis_and_cli", "test_value_checks"),
    m("summary-first-gains", "twr/metrics/summary.py",
      'summary["K1"] = K1[:, :, -1].tolist()',
      'summary["K1"] = K1[:, :, 0].tolist()',
      "test_analysis_and_cli", "test_value_checks"),
    m("steady-error-mean", "twr/studies/uncertainty.py",
      '"steady_error": float(err[late].max()),',
      '"steady_error": float(err[late].mean()),',
      "test_uncertainty_study", "test_mutation_survivors"),
    # --- fast paths -------------------------------------------------------
    m("inputs-held", "sim/inputs.py",
      "w = (t - times[idx - 1]) / (times[idx] - times[idx - 1])",
      "w = 0.0", "test_fast_independent", "test_fast_batch",
      "test_mutation_survivors"),
    m("dopri-dense-output-origin", "engine/dopri.py",
      "_dense(t, h, y, Q, (t_eval[k] - t) / h, ytmp)",
      "_dense(t, h, y, Q, (t_eval[k] - t) / (1.01 * h), ytmp)",
      "test_fast_independent", "test_fast_batch"),
    m("dopri-safety-0.8", "engine/dopri.py",
      "_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0",
      "_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.8, 0.2, 10.0",
      "test_fast_independent", "test_fast_batch"),
    m("batch-final-error-measured", "twr/batch/response.py",
      'for label in (f"robot_{robot}_{axis}_{robot}_true",',
      'for label in (f"robot_{robot}_{axis}_{robot}_measured",',
      "test_fast_batch", "test_fast_sweep", "test_mutation_survivors"),
    m("variant-offset-sign", "twr/sweeps/variants.py",
      'posture("posture_a")[index] += _number(values[name], name)',
      'posture("posture_a")[index] -= _number(values[name], name)',
      "test_fast_sweep"),
    # --- second batch: modules not looked at while writing the tests -----
    m("quantize-floor", "sim/_sampling.py",
      "steps * np.round(values / np.where(", "steps * np.floor(values / np.where(",
      "test_sampled", "test_twr_digital"),
    m("step-count-twice", "twr/stepping.py",
      "        self.samples += 1", "        self.samples += 2",
      "test_twr_digital"),
    m("dynamic-friction-sign", "twr/models/dynamic.py",
      "dx[3] = ((tau_R + tau_L) / R - theta[_D.friction_v] * x[3]) / mass",
      "dx[3] = ((tau_R + tau_L) / R + theta[_D.friction_v] * x[3]) / mass",
      "test_dynamic_robot"),
    m("dynamic-yaw-lever", "twr/models/dynamic.py",
      "dx[4] = (b / (2.0 * R) * (tau_R - tau_L)",
      "dx[4] = (b / R * (tau_R - tau_L)", "test_dynamic_robot"),
    # --- third batch: issue 10's dynamic robot and its study -------------
    m("wrench-moment-lever", "twr/models/dynamic.py",
      "return (0.5 * R * (force + 2.0 * moment / b),",
      "return (0.5 * R * (force + moment / b),",
      "test_velocity_mrac", "test_dynamic_robot"),
    m("velocity-model-friction", "twr/models/velocity_mrac.py",
      "return (-np.diag([d_v / m, d_w / inertia]),",
      "return (-np.diag([d_v / m, d_w / m]),",
      "test_velocity_mrac"),
    m("velocity-mrac-model-bandwidth", "twr/models/velocity_mrac.py",
      "Am, Bm = -wc * np.eye(2), wc * np.eye(2)",
      "Am, Bm = -wc * np.eye(2), 1.01 * wc * np.eye(2)",
      "test_velocity_mrac"),
    m("wheel-speed-half-track", "twr/models/dynamic.py",
      "y[5], y[6] = wheel_pair(x[3], x[4], theta[_D.wheel_radius],",
      "y[5], y[6] = wheel_pair(x[3], 2.0 * x[4], theta[_D.wheel_radius],",
      "test_dynamic_robot"),
    m("nested-feedthrough-all", "engine/codegen.py",
      "            self.through = self.sub.through()",
      "            self.through = set(range(sys_.noutputs))",
      "test_velocity_mrac"),
    m("linear-output-reads-zero-D", "kernel/kernel.py",
      "            if D[i, j] != 0.0:", "            if True:",
      "test_fast_early_stage"),
    m("study-peak-torque-dropped", "twr/studies/uncertainty.py",
      "              else _peak(tau_R, tau_L))", "              else _peak(tau_R))",
      "test_uncertainty_study"),
    m("dynamic-grid-inertia-as-mass", "twr/studies/uncertainty.py",
      "                dataclasses.replace(nominal, inertia=k * inertia))",
      "                dataclasses.replace(nominal, mass=k * m))",
      "test_uncertainty_study"),
    m("shl-hidden-leak-sign", "blocks/shl.py",
      "                                  - kappa * enorm * V[i, k])",
      "                                  + kappa * enorm * V[i, k])",
      "test_shl"),
    m("lyapunov-V-gain-term", "design/lyapunov.py",
      '    V += np.einsum("ikt,kl,ilt->t", Bt, gr_inv, Bt)\n',
      "", "test_lyapunov_features", "test_adaptive_law"),
    m("q-scale-squared", "twr/sweeps/variants.py",
      'changes["Q"] = scale * as_matrix(',
      'changes["Q"] = scale * scale * as_matrix(', "test_fast_sweep"),
    m("circle-direction-ignored", "twr/trajectories.py",
      "omega = (-1.0 if clockwise else 1.0) * v / rho", "omega = v / rho",
      "test_trajectories"),
    m("feasibility-slip-ignored", "twr/feasibility.py",
      "w_R, w_L = wheel_pair(u / opts.slip[0], r / opts.slip[1],",
      "w_R, w_L = wheel_pair(u, r,", "test_trajectories"),
    m("sweep-quantile-percent", "cli/sweep.py",
      "float(np.quantile(values, q))", "float(np.percentile(values, q))",
      "test_fast_sweep"),
    m("markdown-precision", "twr/studies/comparison.py",
      'return f"{value:.{precision}g}"', 'return f"{value:.{precision + 1}g}"',
      "test_comparison"),
    # --- cli --------------------------------------------------------------
    m("compare-json-band", "cli/compare.py",
      'print(json.dumps({"band": args.band, "rows": _records(frame),',
      'print(json.dumps({"band": 0.05, "rows": _records(frame),',
      "test_cli_compare", "test_value_checks"),
    m("compare-band-ignored", "cli/compare.py",
      "frame = comparison_table(responses, args.band)",
      "frame = comparison_table(responses)",
      "test_cli_compare", "test_value_checks"),
    m("paper-figures-not-listed", "cli/paper.py",
      "            written.append(str(out / filename))\n",
      "", "test_analysis_and_cli", "test_value_checks"),
]

#: Mutants known to survive, and why that is acceptable (none now;
#: ``dopri-safety-0.8`` looks equivalent but the engine follows
#: solve_ivp's RK45 step for step, and the tests check that).
EQUIVALENT = {}


def scratch_copy(dest):
    """Copy the files git tracks (and the working changes) to `dest`."""
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"],
                           cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    for name in files:
        src = ROOT / name
        if src.is_file():
            target = dest / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, target)


def check_table(mutants):
    """Stop unless every original text occurs exactly once."""
    bad = []
    for mut in mutants:
        count = (ROOT / mut.path).read_text().count(mut.old)
        if count != 1:
            bad.append(f"{mut.name}: {count} matches in {mut.path}")
        for test in mut.tests:
            if not (ROOT / test).is_file():
                bad.append(f"{mut.name}: no test file {test}")
    if len({mut.name for mut in mutants}) != len(mutants):
        bad.append("mutant names repeat")
    if bad:
        sys.exit("mutation table out of date:\n  " + "\n  ".join(bad))


def run_planted(path, planted, tree, env, tests, timeout, options=()):
    """Write `planted` to `path`, run `tests` in `tree`, restore the file.

    Returns the pytest exit code (None on a timeout), the last line of
    its output and the seconds it took.
    """
    original = path.read_text()
    path.write_text(planted)
    start = time.monotonic()
    try:
        proc = subprocess.run(
            # one process: under xdist a stop at the first failure
            # exits 2 (interrupted), which would read as an error
            [sys.executable, "-m", "pytest", "-x", "-q", "-n", "0", "-p",
             "no:cacheprovider", *options, *tests], cwd=tree, env=env,
            capture_output=True, text=True, timeout=timeout)
        code = proc.returncode
        tail = (proc.stdout.strip().splitlines() or [""])[-1]
    except subprocess.TimeoutExpired:
        code, tail = None, f"timeout after {timeout} s"
    finally:
        path.write_text(original)
    return code, tail, round(time.monotonic() - start, 1)


def run_mutant(mut, tree, env, tests, timeout):
    """Apply `mut` in `tree`, run `tests`, restore; return the result."""
    path = tree / mut.path
    code, tail, seconds = run_planted(
        path, path.read_text().replace(mut.old, mut.new, 1), tree, env,
        tests, timeout)
    status = ("survived" if code == 0 else "caught" if code == 1
              else "timeout" if code is None else "error")
    return {"name": mut.name, "file": mut.path, "tests": list(tests),
            "status": status, "seconds": seconds, "summary": tail}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", action="store_true",
                        help="leave out the test files issue 13 added")
    parser.add_argument("--only", nargs="+", metavar="NAME")
    parser.add_argument("--list", action="store_true")
    parser.add_argument("--baseline", action="store_true",
                        help="run the mutants' test files once, unmutated "
                             "(they must pass)")
    parser.add_argument("--survivors-of", metavar="JSON",
                        help="re-run only the mutants that survived in a "
                             "results file (e.g. results-before.json) and "
                             "write the merged table to results.json")
    parser.add_argument("--timeout", type=float, default=600.0,
                        help="seconds per mutant (default 600)")
    args = parser.parse_args(argv)
    previous = {}
    if args.survivors_of:
        previous = {r["name"]: r for r in
                    json.loads(pathlib.Path(args.survivors_of).read_text())}
        args.only = [name for name, r in previous.items()
                     if r["status"] == "survived"]
    mutants = [mut for mut in MUTANTS
               if args.only is None or mut.name in args.only]
    check_table(mutants)
    if args.list:
        for mut in mutants:
            print(f"{mut.name:34s} {mut.path:36s} {' '.join(mut.tests)}")
        return 0
    results = []
    with tempfile.TemporaryDirectory(prefix="mrac-mutants-") as tmp:
        tree = pathlib.Path(tmp)
        scratch_copy(tree)
        env = dict(os.environ, PYTHONPATH=str(tree),
                   MRAC_CONTROL_CACHE=os.environ.get(
                       "MRAC_CONTROL_MUTATION_CACHE", str(tree / ".cache")))
        if args.baseline:
            tests = sorted({t for mut in mutants for t in mut.tests
                            if not (args.before and t in NEW_TESTS)})
            code = subprocess.run([sys.executable, "-m", "pytest", "-q",
                                   "-p", "no:cacheprovider", *tests],
                                  cwd=tree, env=env).returncode
            return code
        for mut in mutants:
            tests = [t for t in mut.tests
                     if not (args.before and t in NEW_TESTS)]
            result = run_mutant(mut, tree, env, tests, args.timeout)
            results.append(result)
            print(f"{result['status']:9s} {result['seconds']:6.1f} s  "
                  f"{mut.name}", flush=True)
    if previous:
        rerun = {r["name"]: r for r in results}
        results = [rerun.get(name, r) for name, r in previous.items()]
    caught = sum(r["status"] != "survived" for r in results)
    print(f"\n{caught} of {len(results)} caught")
    for r in results:
        if r["status"] == "survived":
            print(f"  survived: {r['name']}"
                  + (f" ({EQUIVALENT[r['name']]})" if r["name"] in EQUIVALENT
                     else ""))
    label = "-before" if args.before else ""
    out = pathlib.Path(__file__).with_name(f"results{label}.json")
    if args.only is None or previous:
        out.write_text(json.dumps(results, indent=1) + "\n")
        print(f"results: {out.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
