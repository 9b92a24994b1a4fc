"""Controllers compared on scenarios: table and overlay figures.

`compare` runs every controller on every scenario and returns one row of
`tracking_metrics` per pair as a `pandas.DataFrame`; `markdown_table`
formats it without extra dependencies; `plot_path_overlay` and
`plot_error_overlay` draw the responses of all controllers on one
scenario. No function calls ``plt.show()``.
"""

import math

import control as ct
import numpy as np
import pandas as pd

from ..control.registry import controller_blocks
from ..scenario import Scenario
from ..scenarios import SCENARIOS, get_scenario
from ..simulate import simulate
from ..metrics.tracking import METRIC_NAMES, tracking_metrics
from ..plots.responses import figure_and_axes
from ..metrics.signals import position_error, signal

__all__ = ["DEFAULT_CONTROLLERS", "DEFAULT_SCENARIOS", "TABLE_COLUMNS",
           "run_comparison", "comparison_table", "compare", "markdown_table",
           "plot_path_overlay", "plot_error_overlay"]

#: Controllers compared by default (keys of `mrac_control.twr.CONTROLLERS`).
DEFAULT_CONTROLLERS = ("mrac", "lqr", "place", "kanayama")
#: Scenarios compared by default (keys of `mrac_control.twr.SCENARIOS`).
DEFAULT_SCENARIOS = tuple(SCENARIOS)
#: Columns of the printed comparison table and their headers.
TABLE_COLUMNS = {
    "scenario": "scenario", "controller": "controller",
    "iae_position": "IAE pos [m s]", "itae_position": "ITAE pos [m s^2]",
    "rms_position": "RMS pos [m]", "peak_position": "peak pos [m]",
    "final_position": "final pos [m]", "settling_time": "settle [s]",
    "iae_heading": "IAE head [rad s]", "control_effort": "effort",
    "peak_u_a": "peak u_a [m/s]", "peak_r_a": "peak r_a [rad/s]",
}


def _labelled(items, name, label_of):
    """Return [(label, item)], rejecting an empty list or repeated labels."""
    if isinstance(items, (str, Scenario, ct.InputOutputSystem)):
        items = (items,)
    pairs = [(label_of(item), item) for item in items]
    if not pairs:
        raise ValueError(f"{name}: expected at least one entry")
    labels = [label for label, _ in pairs]
    repeated = sorted({label for label in labels if labels.count(label) > 1})
    if repeated:
        raise ValueError(f"{name}: repeated names {repeated}")
    return pairs


def _controller_label(controller):
    if isinstance(controller, str):
        return controller
    if isinstance(controller, ct.InputOutputSystem):
        return controller.name
    raise TypeError(f"controllers: expected names or control IO systems, "
                    f"got {type(controller).__name__}")


def run_comparison(controllers=DEFAULT_CONTROLLERS,
                   scenarios=DEFAULT_SCENARIOS, horizon=None):
    """Simulate every controller on every scenario.

    Parameters
    ----------
    controllers : sequence of str or control.InputOutputSystem, optional
        Names of `mrac_control.twr.CONTROLLERS` or users' blocks
        (labelled by their ``name``). Default `DEFAULT_CONTROLLERS`.
    scenarios : sequence of str or Scenario, optional
        Names of `mrac_control.twr.SCENARIOS` or `Scenario` objects
        (labelled by their ``name``). Default all registered scenarios.
    horizon : float, optional
        Horizon of every run; default each scenario's own ``horizon``.

    Returns
    -------
    dict
        ``{scenario_label: {controller_label: TimeResponseData}}`` in the
        order given.

    Raises
    ------
    ValueError
        For an unknown controller or scenario name, or repeated names.
    """
    ctrl_pairs = _labelled(controllers, "controllers", _controller_label)
    scen_pairs = _labelled(scenarios, "scenarios",
                           lambda s: get_scenario(s).name)
    # resolve every name before the first (slow) simulation
    resolved = [get_scenario(s) for _, s in scen_pairs]
    for _, controller in ctrl_pairs:
        controller_blocks(controller, resolved[0])
    return {label: {name: simulate(scenario, horizon, controller=controller)
                    for name, controller in ctrl_pairs}
            for (label, _), scenario in zip(scen_pairs, resolved)}


def comparison_table(responses, band=0.05):
    """Return the metrics of nested responses as a DataFrame.

    Parameters
    ----------
    responses : dict
        ``{scenario: {controller: TimeResponseData}}``, as returned by
        `run_comparison`.
    band : float, optional
        Settling band of the position error (default 0.05 m).

    Returns
    -------
    pandas.DataFrame
        One row per (scenario, controller) with columns ``scenario``,
        ``controller`` and the keys of `METRIC_NAMES` (see
        `mrac_control.twr.metrics.tracking.metrics_from_arrays`); a settling
        time of NaN means the error does not stay inside the band.
    """
    rows = [{"scenario": scen, "controller": ctrl,
             **tracking_metrics(response, band)}
            for scen, by_ctrl in responses.items()
            for ctrl, response in by_ctrl.items()]
    frame = pd.DataFrame.from_records(
        rows, columns=["scenario", "controller", *METRIC_NAMES])
    frame["settling_time"] = frame["settling_time"].astype(float)
    return frame


def compare(controllers=DEFAULT_CONTROLLERS, scenarios=DEFAULT_SCENARIOS,
            horizon=None, band=0.05):
    """Run controllers on scenarios and tabulate their metrics.

    `run_comparison` followed by `comparison_table`.

    Parameters
    ----------
    controllers, scenarios : sequence, optional
        Controllers and scenarios, see `run_comparison`.
    horizon : float, optional
        Horizon (s), see `run_comparison`.
    band : float, optional
        Settling band of the position error (default 0.05 m).

    Returns
    -------
    pandas.DataFrame
        One row per controller x scenario, see `comparison_table`.
    """
    return comparison_table(run_comparison(controllers, scenarios, horizon),
                            band)


def _cell(value, precision, na_rep):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return na_rep
    if isinstance(value, (float, np.floating)):
        return f"{value:.{precision}g}"
    return str(value).replace("|", "\\|")


def markdown_table(frame, columns=None, precision=3, na_rep="-"):
    """Format a DataFrame as a GitHub-flavoured markdown table.

    Parameters
    ----------
    frame : pandas.DataFrame
        E.g. the result of `compare`.
    columns : dict or sequence of str, optional
        Columns to show: a mapping column -> header, or a list of
        column names (used as headers). Default `TABLE_COLUMNS` when the
        frame has all of them, else every column.
    precision : int, optional
        Significant digits of floats (default 3).
    na_rep : str, optional
        Text of missing values (a settling time that never came).

    Returns
    -------
    str
        The table, one line per row, text left- and numbers
        right-aligned.

    Raises
    ------
    ValueError
        If a requested column is not in the frame.
    """
    if not isinstance(frame, pd.DataFrame):
        raise TypeError(f"frame: expected a pandas.DataFrame, got "
                        f"{type(frame).__name__}")
    if columns is None:
        columns = (TABLE_COLUMNS if set(TABLE_COLUMNS) <= set(frame.columns)
                   else list(frame.columns))
    if not isinstance(columns, dict):
        columns = {name: name for name in columns}
    missing = [name for name in columns if name not in frame.columns]
    if missing:
        raise ValueError(f"columns: not in the frame: {missing}")
    if isinstance(precision, bool) or not isinstance(precision, int) \
            or precision < 1:
        raise ValueError(f"precision: must be an integer >= 1, got "
                         f"{precision!r}")
    numeric = {name: pd.api.types.is_numeric_dtype(frame[name])
               for name in columns}
    lines = ["| " + " | ".join(columns.values()) + " |",
             "|" + "|".join("---:" if numeric[name] else ":---"
                            for name in columns) + "|"]
    for _, row in frame.iterrows():
        lines.append("| " + " | ".join(_cell(row[name], precision, na_rep)
                                       for name in columns) + " |")
    return "\n".join(lines)


def _one_scenario(responses):
    if not isinstance(responses, dict) or not responses:
        raise ValueError("responses: expected a non-empty dict "
                         "{controller: TimeResponseData} of one scenario")
    return responses


def plot_path_overlay(responses, ax=None, title=None):
    """Draw the x-y path of robot A under every controller.

    Parameters
    ----------
    responses : dict
        ``{controller: TimeResponseData}`` on one scenario (one entry of
        `run_comparison`); the reference path is taken from the first.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure when omitted.
    title : str, optional
        Axes title; default names the scenario.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, not shown: the caller shows or saves it.
    """
    responses = _one_scenario(responses)
    fig, ax = figure_and_axes(ax, figsize=(6, 6))
    first = next(iter(responses.values()))
    ax.plot(signal(first, "x_b"), signal(first, "y_b"), "k--", lw=2,
            label="reference (TWR B)")
    ax.plot(signal(first, "x_b")[0], signal(first, "y_b")[0], "ko")
    for label, response in responses.items():
        x, y = signal(response, "x_a"), signal(response, "y_a")
        line, = ax.plot(x, y, label=label)
        ax.plot(x[0], y[0], "o", color=line.get_color())
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    ax.legend(loc="best")
    scenario = getattr(first, "scenario", None)
    ax.set_title(title if title is not None else
                 f"Paths of TWR A: {getattr(scenario, 'name', '')}")
    return fig


def plot_error_overlay(responses, ax=None, band=0.05, log=True, ymin=1e-6,
                       title=None):
    """Draw the position error against time under every controller.

    Parameters
    ----------
    responses : dict
        ``{controller: TimeResponseData}`` on one scenario.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure when omitted.
    band : float or None, optional
        Draw the settling band at this error (default 0.05 m); None
        for no band.
    log : bool, optional
        Logarithmic error axis (default True), which shows the decay
        rates as slopes.
    ymin : float or None, optional
        Lower limit of a logarithmic axis (default 1e-6 m): below it the
        error is at the resolution of the integrator (relative tolerance
        1e-6 on positions of metres), not a property of the controller.
        None leaves the limit to matplotlib.
    title : str, optional
        Axes title; default names the scenario.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, not shown: the caller shows or saves it.
    """
    responses = _one_scenario(responses)
    fig, ax = figure_and_axes(ax, figsize=(8, 4.5))
    for label, response in responses.items():
        ax.plot(response.time, position_error(response), label=label)
    if band is not None:
        ax.axhline(band, color="grey", ls=":", label=f"band {band:g} m")
    if log:
        ax.set_yscale("log")
        if ymin is not None:
            ax.set_ylim(bottom=ymin)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("position error [m]")
    ax.grid(True, which="both" if log else "major", alpha=0.5)
    ax.legend(loc="best")
    scenario = getattr(next(iter(responses.values())), "scenario", None)
    ax.set_title(title if title is not None else
                 f"Position error: {getattr(scenario, 'name', '')}")
    return fig
