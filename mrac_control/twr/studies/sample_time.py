"""How slow may the digital controller run? The sample-time study.

`sample_time_study` simulates each controller with a digital
implementation (`mrac_control.twr.simulate(..., sample_time=Ts)`) on a
grid of sample times and reports the tracking metrics and, per
controller, the largest sample time at which the loop still converges.

A run converges only if its response settles *and* its loop is stable:
the frozen-gain sampled loop at the end of the run must have spectral
radius below 1,
at the last gains and at the gains their final trend predicts. A slowly
diverging run (the paper MRAC's K1[0,0] creeping past 2/Ts) fails that
test long before its error leaves the band.
"""

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..._validation import as_positive_scalar, as_vector
from ..scenarios import get_scenario
from ...sim.response import Guards
from ._frozen import FrozenLoop
from ..sampled import simulate_sampled
from .comparison import (DEFAULT_CONTROLLERS, TABLE_COLUMNS,
                         _controller_label, _labelled)
from ..metrics.tracking import METRIC_NAMES, tracking_metrics
from ..plots.responses import figure_and_axes
from ..metrics.signals import position_error

__all__ = ["SampleTimeStudy", "sample_time_study", "plot_sample_time_study",
           "DEFAULT_SAMPLE_TIMES"]

#: Sample times of the study (s): 1 ms to 0.5 s.
DEFAULT_SAMPLE_TIMES = (0.001, 0.002, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05, 0.1,
                        0.2, 0.3, 0.4, 0.5)


@dataclass(frozen=True)
class SampleTimeStudy:
    """Result of `sample_time_study`.

    The parameters are its fields.

    Parameters
    ----------
    table : pandas.DataFrame
        One row per (controller, sample_time): ``converged``,
        ``diverged`` (the simulation stopped), ``final_window_error``
        (largest position error over the final window, m),
        ``frozen_radius`` and ``predicted_radius`` (spectral radius per
        sample of the frozen-gain loop at the last gains and at the
        gains their final trend predicts; NaN when diverged or not
        checked) and the metrics of `tracking_metrics` (NaN when
        diverged).
    limits : dict
        Largest sample time (s) of the grid up to which every sample
        time converges, per controller; None if the smallest fails.
    criterion : str
        The convergence criterion, in words.
    scenario : str
        Name of the scenario.
    """

    table: pd.DataFrame
    limits: dict
    criterion: str
    scenario: str

    def markdown(self, metric="iae_position", digits=3):
        """Return a markdown table: limits and one metric per Ts.

        A limit at the end of the grid is shown as ``>= Ts``: the
        controller may converge at larger sample times too. A run that
        did not converge reads ``diverged`` (the simulation stopped),
        ``unstable`` (its frozen-gain loop has spectral radius >= 1 at
        the last or the predicted gains) or ``no conv.`` (its error
        left the band).

        Parameters
        ----------
        metric : str, optional
            A column of `table` shown for converged runs; default
            ``'iae_position'``.
        digits : int, optional
            Significant digits of the metric. Default 3.

        Returns
        -------
        str
            The table, one line per controller.
        """
        times = sorted(self.table["sample_time"].unique())
        head = ["controller", "largest stable Ts [s]",
                *(f"{1000 * t:g} ms" for t in times)]
        lines = ["| " + " | ".join(head) + " |",
                 "|:---|" + "---:|" * (len(head) - 1)]
        for name, limit in self.limits.items():
            rows = self.table[self.table["controller"] == name]
            cells = []
            for t in times:
                row = rows[rows["sample_time"] == t].iloc[0]
                cells.append(f"{row[metric]:.{digits}g}" if row["converged"]
                             else "diverged" if row["diverged"]
                             else "unstable" if _loop_failed(row)
                             else "no conv.")
            shown = ("none" if limit is None else f">= {limit:g}"
                     if limit == times[-1] else f"{limit:g}")
            lines.append("| " + " | ".join([name, shown, *cells]) + " |")
        return "\n".join(lines)


def _settled(response, band, window):
    """Whether a response stayed in the band, and its final-window error."""
    if getattr(response, "diverged", False):
        return False, float("nan")
    time = np.asarray(response.time)
    late = time >= time[-1] * (1 - window)
    error = position_error(response)
    worst = float(np.max(error[late]))
    return bool(np.all(np.isfinite(error)) and worst < band), worst


def _loop_radii(frozen, response, window):
    """(frozen, predicted) radii of a run's loop; NaN when not checked."""
    if frozen is None or getattr(response, "diverged", False):
        return float("nan"), float("nan")
    samples = response.samples
    states = np.asarray(samples.states, dtype=float).reshape(
        -1, len(samples.time))
    time = np.asarray(samples.time)
    steps = int(np.sum(time >= time[-1] * (1 - window))) - 1
    return frozen.radii(states, max(steps, 1))


def _loop_failed(row):
    """Whether a row's frozen-gain loop test failed (radius >= 1)."""
    return any(not math.isnan(r) and not r < 1.0
               for r in (row.get("frozen_radius", math.nan),
                         row.get("predicted_radius", math.nan)))


def _decision(settled, frozen_radius, predicted_radius):
    """A run converges: settled, and its frozen loop stable (NaN: unchecked).

    Both radii must be < 1 (an infinite one fails); a NaN radius (the
    loop was not checked) leaves the decision to `settled`.
    """
    if not settled:
        return False
    return all(math.isnan(r) or r < 1.0
               for r in (frozen_radius, predicted_radius))


def sample_time_study(scenario="paper", controllers=DEFAULT_CONTROLLERS,
                      sample_times=DEFAULT_SAMPLE_TIMES, horizon=None,
                      band=0.05, window=0.2, discretization=None, delay=0.0,
                      quantization=None, state_bound=1e6, command_bound=1e3):
    """Tracking metrics of digital controllers as Ts grows.

    Each controller runs digitally on the scenario at each sample time
    (`mrac_control.twr.simulate` with ``sample_time``). **Criterion:** a
    run converges when the simulation did not diverge (no state beyond
    `state_bound`, no command beyond `command_bound`, nothing
    non-finite), robot A's true position error stays under `band`
    over the final `window` fraction of the horizon, and the loop is
    stable at the end: the sampled loop with the gains frozen
    (controller linearised at zero error, `linearized_plant` at the
    reference's final velocities, ZOH and `delay`) has spectral radius
    below 1, both at the last gains and at the gains predicted by
    continuing their change over the final window as a geometric series
    (the adaptation's increments are quadratic in the error, so they
    shrink by rho^2 per sample). The response alone cannot tell a slow
    divergence from convergence: at the default 30 s the paper MRAC at
    Ts = 0.225 s ends in its band, but K1[0,0] has passed 2/Ts and the
    run diverges at about 47 s; its frozen loop's radius is 1.07. The
    loop test needs a kinematic robot A (it is skipped, NaN, with
    ``scenario.robot`` set) and ignores quantisation. The
    limit of a controller is the largest grid value Ts such that every
    grid value up to Ts converges.

    Parameters
    ----------
    scenario : str or Scenario, optional
        Default ``'paper'``.
    controllers : sequence of str or control.InputOutputSystem, optional
        Default `DEFAULT_CONTROLLERS` (MRAC, LQR, pole placement,
        Kanayama).
    sample_times : sequence of float, optional
        Sample times (s), each > 0; default `DEFAULT_SAMPLE_TIMES`.
    horizon : float, optional
        Horizon; default the scenario's.
    band : float, optional
        Position-error band (m) of the criterion, default 0.05.
    window : float, optional
        Final fraction of the horizon checked, in (0, 1]; default 0.2.
    discretization : str, optional
        Discretisation of the laws, see `mrac_control.twr.simulate`.
    delay : float or dict, optional
        Computation delay (s), see `mrac_control.twr.simulate`.
    quantization : float or dict, optional
        Measurement quantisation, see `mrac_control.twr.simulate`.
    state_bound : float, optional
        Divergence bound of the states (default 1e6).
    command_bound : float, optional
        Divergence bound of the commands u_a [m/s], r_a [rad/s] (default
        1e3, far beyond any robot; exploding commands make the robot's
        equations stiff, so the bound also keeps such runs short).

    Returns
    -------
    SampleTimeStudy
        The table of runs, the limits per controller and the criterion.

    Raises
    ------
    ValueError
        For an empty or non-positive grid, an unknown name, or `window`
        outside (0, 1].
    """
    scenario = get_scenario(scenario)
    pairs = _labelled(controllers, "controllers", _controller_label)
    times = np.sort(as_vector(sample_times, "sample_times"))
    if times.size == 0 or np.any(times <= 0):
        raise ValueError("sample_times: expected sample times > 0")
    window = as_positive_scalar(window, "window")
    if window > 1:
        raise ValueError(f"window: must be in (0, 1], got {window}")
    rows, limits = [], {}
    for label, controller in pairs:
        limit, failed = None, False
        for Ts in times:
            response = simulate_sampled(
                scenario, horizon, controller=controller,
                sample_time=float(Ts),
                delay=delay, quantization=quantization,
                discretization=discretization,
                guards=Guards(state_bound=state_bound, on_divergence="flag"),
                velocity_bound=command_bound)
            settled, worst = _settled(response, band, window)
            frozen = (None if scenario.robot is not None else FrozenLoop(
                scenario, float(Ts), controller, discretization, delay,
                float(response.time[-1])))
            rho, rho_next = _loop_radii(frozen, response, window)
            ok = _decision(settled, rho, rho_next)
            metrics = (dict.fromkeys(METRIC_NAMES, np.nan)
                       if response.diverged else tracking_metrics(response, band))
            rows.append({"controller": label, "sample_time": float(Ts),
                         "converged": ok, "diverged": bool(response.diverged),
                         "final_window_error": worst,
                         "frozen_radius": rho, "predicted_radius": rho_next,
                         **metrics})
            failed = failed or not ok
            limit = limit if failed else float(Ts)
        limits[label] = limit
    table = pd.DataFrame.from_records(rows)
    table["settling_time"] = table["settling_time"].astype(float)
    criterion = (f"no divergence (|state| <= {state_bound:g}, |command| <= "
                 f"{command_bound:g}) and position error < {band:g} m over "
                 f"the final {100 * window:g} % of the horizon, and the "
                 f"frozen-gain sampled loop stable at the end (spectral "
                 f"radius < 1 at the last and at the predicted gains)")
    return SampleTimeStudy(table, limits, criterion, scenario.name)


def plot_sample_time_study(study, metric="iae_position"):
    """Plot a metric against the sample time, one line per controller.

    Parameters
    ----------
    study : SampleTimeStudy
        The result of `sample_time_study`.
    metric : str, optional
        A column of ``study.table``; default ``'iae_position'``.

    Returns
    -------
    matplotlib.figure.Figure
        Log-log axes; crosses mark runs that did not converge (drawn at
        the top of the axes) and dotted lines the limits.
    """
    if metric not in study.table.columns:
        raise ValueError(f"metric: not a column of the study; choose one of "
                         f"{sorted(study.table.columns)}")
    fig, ax = figure_and_axes(None, figsize=(7, 4))
    finite = study.table.loc[study.table["converged"], metric]
    top = float(finite.max()) * 3 if finite.size else 1.0
    for name, limit in study.limits.items():
        rows = study.table[study.table["controller"] == name]
        good = rows[rows["converged"]]
        line, = ax.loglog(good["sample_time"], good[metric], "o-", label=name)
        bad = rows[~rows["converged"]]
        ax.plot(bad["sample_time"], np.full(len(bad), top), "x",
                color=line.get_color())
        if limit is not None:
            ax.axvline(limit, color=line.get_color(), ls=":", lw=1)
    ax.set_xlabel("sample time Ts [s]")
    ax.set_ylabel(TABLE_COLUMNS.get(metric, metric))
    ax.set_title(f"{study.scenario}: {metric} of the digital controllers "
                 f"(x: not converged)")
    ax.legend()
    return fig
