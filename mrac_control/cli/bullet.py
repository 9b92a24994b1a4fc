"""``mrac-twr bullet``: the controllers on the Bullet Husky."""

import importlib
import json
import sys

from .compare import _records
from .options import check_horizon, check_out_dir, positive_float

__all__ = ["add_parser", "run", "HELP"]

#: The subcommand's line in ``mrac-twr --help``.
HELP = "run controllers on the Bullet Husky (extra 'bullet')"


def add_parser(subparsers):
    """Add the ``bullet`` subcommand (its choices: the study's names)."""
    from .names import (HUSKY_CONTROLLERS, HUSKY_INNER_LOOPS,
                        HUSKY_TRAJECTORIES)

    parser = subparsers.add_parser(
        "bullet", help=HELP,
        description="Drive Clearpath's Husky in the Bullet physics engine "
                    "(needs the extra 'bullet': pip install "
                    "\"mrac_control[bullet]\") with each controller on each "
                    "trajectory, built for and clipped to the Husky's limits "
                    "(1.0 m/s, 2.0 rad/s), started 1 m off, with or without "
                    "an inner loop on the measured velocities; print the "
                    "table of late position error (mean over the last "
                    "quarter), IAE, peak demands, fraction of samples at a "
                    "limit, flipped, diverged and the learned and measured "
                    "turning efficiency; with --out, write a figure of the "
                    "paths and position errors per trajectory (PNG).")
    parser.add_argument("--controller", action="extend", nargs="+",
                        choices=HUSKY_CONTROLLERS, metavar="NAME",
                        help="controller(s) to run (default all: "
                             f"{', '.join(HUSKY_CONTROLLERS)})")
    parser.add_argument("--trajectory", action="extend", nargs="+",
                        choices=HUSKY_TRAJECTORIES, metavar="NAME",
                        help="trajectory(ies): circle (4 m, 0.8 m/s) or "
                             "figure-eight (4 m x 2 m, period 40 s); "
                             "default circle")
    parser.add_argument("--inner", action="extend", nargs="+",
                        choices=HUSKY_INNER_LOOPS, metavar="LOOP",
                        help="inner velocity loop(s): none, pi or adaptive "
                             "(default none)")
    parser.add_argument("--horizon", type=positive_float, default=40.0,
                        metavar="SECONDS", help="horizon (default 40)")
    parser.add_argument("--sample-time", type=positive_float, default=0.02,
                        metavar="SECONDS", dest="sample_time",
                        help="sample time of the controllers (default 0.02)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="folder of the figures (default: no figures)")
    parser.add_argument("--json", action="store_true",
                        help="print the table as JSON records")
    return parser


def _figure(responses, trajectory):
    """Paths and position errors of every controller on one trajectory."""
    import matplotlib.pyplot as plt

    from ..twr.studies.comparison import plot_error_overlay, plot_path_overlay

    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 5),
                                      gridspec_kw={"width_ratios": [1, 1.4]})
    plot_path_overlay(responses, ax=left, title=f"Husky: {trajectory}")
    plot_error_overlay(responses, ax=right, band=None,
                       title="position error")
    return fig


def run(args):
    """Run the subcommand; return the exit code."""
    from ..twr.studies.husky_study import (HUSKY_CONTROLLERS, STUDY_COLUMNS,
                                           husky_study)

    try:                        # the module, not a package attribute
        importlib.import_module("..twr.bullet", __package__)
    except ImportError as exc:
        print(f"mrac-twr bullet: error: {exc}", file=sys.stderr)
        return 2
    controllers = tuple(dict.fromkeys(args.controller or HUSKY_CONTROLLERS))
    trajectories = tuple(dict.fromkeys(args.trajectory or ("circle",)))
    inner_loops = tuple(dict.fromkeys(args.inner or ("none",)))
    check_horizon(args.horizon, args.sample_time)
    out = None if args.out is None else check_out_dir(args.out)
    result = husky_study(controllers, trajectories, args.horizon,
                         inner_loops=inner_loops,
                         sample_time=args.sample_time, progress=True,
                         return_responses=out is not None)
    frame, responses = result if out is not None else (result, {})
    written = []
    if out is not None:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        out.mkdir(parents=True, exist_ok=True)
        for trajectory in trajectories:
            fig = _figure({(name if inner == "none" else f"{name}+{inner}"):
                           responses[name, inner, trajectory]
                           for name in controllers for inner in inner_loops},
                          trajectory)
            path = out / f"bullet_{trajectory}.png"
            fig.savefig(path, dpi=120, bbox_inches="tight")
            plt.close(fig)
            written.append(str(path))
    if args.json:
        print(json.dumps({"horizon": args.horizon,
                          "sample_time": args.sample_time,
                          "rows": _records(frame), "figures": written},
                         indent=2))
        return 0
    from ..twr.studies.comparison import markdown_table

    print(markdown_table(frame, columns=list(STUDY_COLUMNS)))
    print("\nlate_error: mean position error over the last quarter "
          "[m]; iae [m s]; peak_u [m/s], peak_r [rad/s]: largest "
          "demands of the outer controller; at_limit: fraction of "
          "samples asking for more than 1.0 m/s or 2.0 rad/s (clipped); "
          "learned/measured_efficiency: the adaptive inner loop's "
          "Lambda_r and the measured turn rate over the applied one, "
          "last quarter")
    if written:
        print("figures: " + ", ".join(written))
    return 0
