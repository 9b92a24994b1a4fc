"""``mrac-twr compare --uncertainty``: controllers over uncertain robots."""

import json
import math

from .paper import figure_folder

__all__ = ["add_arguments", "run_uncertainty", "study_grid", "ROBOTS"]

#: Robots of ``--robot``.
ROBOTS = ("kinematic", "dynamic", "both")


def add_arguments(parser):
    """Add the options of the uncertainty study to ``compare``."""
    from .names import DYNAMIC_CASES, UNCERTAINTY_CASES

    parser.add_argument(
        "--uncertainty", nargs="*", metavar="CASE", default=None,
        help="run the uncertainty study instead (paper scenario, robot A "
             "with slip, unequal wheels, mid-run steps; see --robot); "
             "optional case names, default all of the robot's: "
             + "; ".join(UNCERTAINTY_CASES) + "; " + "; ".join(DYNAMIC_CASES))
    parser.add_argument(
        "--robot", choices=ROBOTS, default=None,
        help="robot A of the uncertainty study (implies --uncertainty): "
             "'kinematic' (default; slip, wheel radii, ground steps), "
             "'dynamic' (torque-driven, mass and inertia 0.5x-3x and a "
             "payload at t = 10 s, under a PI and an adaptive inner "
             "velocity loop) or 'both'")


def study_grid(robot, cases):
    """Return the study's grid for ``--robot`` and ``--uncertainty``.

    Parameters
    ----------
    robot : {'kinematic', 'dynamic', 'both'} or None
        The ``--robot`` option (None: kinematic).
    cases : list of str or None
        The ``--uncertainty`` case names (empty or None: all).

    Returns
    -------
    dict
        Case name -> (robot, t_change) for `uncertainty_study`.

    Raises
    ------
    ValueError
        If a case is not in the robot's grid.
    """
    from ..twr.studies.uncertainty import dynamic_grid, uncertainty_grid

    robot = robot or "kinematic"
    grid = {}
    if robot in ("kinematic", "both"):
        grid.update(uncertainty_grid())
    if robot in ("dynamic", "both"):
        grid.update(dynamic_grid())
    if cases:
        unknown = [case for case in cases if case not in grid]
        if unknown:
            raise ValueError(f"--uncertainty: unknown case(s) {unknown} for "
                             f"--robot {robot}; choose from {list(grid)}")
        grid = {case: grid[case] for case in cases}
    return grid


def _records(frame):
    return [{key: (None if isinstance(value, float) and math.isnan(value)
                   else value) for key, value in row.items()}
            for row in frame.to_dict(orient="records")]


def run_uncertainty(args):
    """Run the study for parsed ``compare`` arguments; return exit code."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..twr.studies.uncertainty import (PLOT_CHANNELS, STUDY_CONTROLLERS,
                                           plot_uncertainty_study,
                                           uncertainty_study,
                                           uncertainty_table)

    grid = study_grid(args.robot, args.uncertainty)
    controllers = tuple(dict.fromkeys(args.controller or STUDY_CONTROLLERS))
    horizon = 30.0 if args.horizon is None else args.horizon
    out = figure_folder(args)
    frame = uncertainty_study(controllers, grid, horizon=horizon,
                              engine="auto", progress=True)
    written = []
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        for channel in PLOT_CHANNELS:
            if any(case.startswith(channel + "=") for case in grid):
                fig = plot_uncertainty_study(frame, channel)
                path = out / f"uncertainty_{channel.replace(' ', '_')}.png"
                fig.savefig(path, dpi=120, bbox_inches="tight")
                plt.close(fig)
                written.append(str(path))
    if args.json:
        print(json.dumps({"horizon": horizon, "rows": _records(frame),
                          "figures": written}, indent=2))
    else:
        print(uncertainty_table(frame))
        print(f"\nsteady position error [m]: largest over the last 5 s of "
              f"the horizon of {horizon:g} s ('div': the run diverged)\n")
        print(uncertainty_table(frame, metric="iae_after"))
        print("\nIAE of the position error after the change [m s] (from "
              "t = 0 for constant cases)")
        if written:
            print("figures: " + ", ".join(written))
    return 0
