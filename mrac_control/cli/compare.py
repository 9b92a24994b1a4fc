"""``mrac-twr compare``: MRAC against the baselines."""

import json
import math

from .options import check_horizon, positive_float
from .paper import figure_folder

__all__ = ["add_parser", "run", "HELP"]

#: The subcommand's line in ``mrac-twr --help``.
HELP = "compare MRAC with LQR, pole placement and Kanayama"


def add_parser(subparsers):
    """Add the ``compare`` subcommand (its choices: the registries' names)."""
    from .names import (CONTROLLERS, DEFAULT_CONTROLLERS, DEFAULT_SCENARIOS,
                        SCENARIOS)
    from .uncertainty import add_arguments

    parser = subparsers.add_parser(
        "compare", help=HELP,
        description="Run every controller on every scenario, print the "
                    "table of tracking metrics (markdown) and write overlay "
                    "plots of the x-y paths and of the position error per "
                    "scenario as PNG.")
    parser.add_argument("--scenario", action="extend", nargs="+",
                        choices=SCENARIOS, metavar="NAME",
                        help="scenario(s) to run (default all: "
                             f"{', '.join(DEFAULT_SCENARIOS)})")
    parser.add_argument("--controller", action="extend", nargs="+",
                        choices=CONTROLLERS, metavar="NAME",
                        help="controller(s) to run (default all: "
                             f"{', '.join(DEFAULT_CONTROLLERS)})")
    parser.add_argument("--horizon", type=positive_float, default=None,
                        metavar="SECONDS",
                        help="horizon (default each scenario's own)")
    parser.add_argument("--band", type=positive_float, default=0.05,
                        metavar="METRES",
                        help="settling band of the position error "
                             "(default 0.05)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="folder of the figures (default ./figures; "
                             "with --json, no figures unless given)")
    parser.add_argument("--json", action="store_true",
                        help="print the table as JSON records")
    add_arguments(parser)
    return parser


def _records(frame):
    """Return the table as JSON-ready records (NaN becomes None)."""
    return [{key: (None if isinstance(value, float) and math.isnan(value)
                   else value) for key, value in row.items()}
            for row in frame.to_dict(orient="records")]


def run(args):
    """Run the subcommand; return the exit code."""
    if args.uncertainty is not None or args.robot is not None:
        from .uncertainty import run_uncertainty

        return run_uncertainty(args)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..twr.scenarios import SCENARIOS
    from ..twr.studies.comparison import (DEFAULT_CONTROLLERS,
                                          DEFAULT_SCENARIOS, comparison_table,
                                          markdown_table, plot_error_overlay,
                                          plot_path_overlay, run_comparison)

    scenarios = tuple(dict.fromkeys(args.scenario or DEFAULT_SCENARIOS))
    controllers = tuple(dict.fromkeys(args.controller or DEFAULT_CONTROLLERS))
    for name in scenarios:
        check_horizon(args.horizon, SCENARIOS[name]().output_spacing)
    out = figure_folder(args)
    responses = run_comparison(controllers, scenarios, args.horizon)
    frame = comparison_table(responses, args.band)
    written = []
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    for scenario, by_controller in (responses.items() if out is not None
                                    else ()):
        for suffix, draw in (("paths", plot_path_overlay),
                             ("error", plot_error_overlay)):
            kwargs = {"band": args.band} if suffix == "error" else {}
            fig = draw(by_controller, **kwargs)
            path = out / f"compare_{scenario}_{suffix}.png"
            fig.savefig(path, dpi=120, bbox_inches="tight")
            plt.close(fig)
            written.append(str(path))
    if args.json:
        print(json.dumps({"band": args.band, "rows": _records(frame),
                          "figures": written}, indent=2))
    else:
        print(markdown_table(frame))
        print(f"\nsettle: time after which the position error stays under "
              f"{args.band:g} m ('-': never); effort: integral of "
              f"u_1^2 + u_2^2")
        if written:
            print("figures: " + ", ".join(written))
    return 0
