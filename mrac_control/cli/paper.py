"""``mrac-twr paper``: reproduce the paper's Sec. 4 simulation."""

import json

from .options import check_horizon, check_out_dir, positive_float

__all__ = ["add_parser", "run", "format_summary", "figure_names", "HELP"]

#: The subcommand's line in ``mrac-twr --help``.
HELP = "run the paper's scenario and write Figs. 3 and 4"

#: Figures written by ``paper``: file stem -> (function of
#: `mrac_control.twr.plots` drawing it, title).
FIGURES = {"fig3_paths": ("plot_paths", "Trajectories of TWR A and TWR B"),
           "fig4_postures": ("plot_postures", "Posture of TWR A and TWR B"),
           "gains": ("plot_gains", "Adaptive gains")}


def add_parser(subparsers):
    """Add the ``paper`` subcommand."""
    parser = subparsers.add_parser(
        "paper", help=HELP,
        description="Simulate the paper's Sec. 4 scenario, write Fig. 3 "
                    "(paths), Fig. 4 (postures) and the gains as PNG, and "
                    "print a summary.")
    parser.add_argument("--horizon", type=positive_float, default=None,
                        metavar="SECONDS", help="horizon (default 30 s)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="folder of the figures (default ./figures; "
                             "with --json, no figures unless given)")
    parser.add_argument("--json", action="store_true",
                        help="print the summary as JSON")
    parser.add_argument("--sample-time", type=positive_float, default=None,
                        metavar="SECONDS", dest="sample_time",
                        help="run the controller digitally at this sample "
                             "time (default: continuous)")
    parser.add_argument("--delay", type=float, default=0.0,
                        metavar="SAMPLES",
                        help="measurement delay in samples (with "
                             "--sample-time; default 0)")
    return parser


def figure_folder(args):
    """The checked folder of the figures, or None (--json without --out)."""
    if args.out is None:
        return None if args.json else check_out_dir("figures")
    return check_out_dir(args.out)


def figure_names(sample_time=None, delay=0.0):
    """Return {file name: (drawing function, title)} of one run.

    A continuous run writes ``fig3_paths.png``, ``fig4_postures.png`` and
    ``gains.png`` with the plain titles. A sampled run adds
    ``_Ts<sample_time>`` to each name (and ``_delay<delay>`` with a
    delay) and says so in each title, so that it never overwrites the
    continuous run's figures: ``--sample-time 0.05`` writes
    ``fig3_paths_Ts0.05.png`` titled "... (sampled, Ts = 0.05 s)".

    Parameters
    ----------
    sample_time : float, optional
        Sample time of the digital controller (s); None: continuous.
    delay : float, optional
        Measurement delay in samples (with `sample_time`).

    Returns
    -------
    dict
        File name -> (function drawing the figure from a response,
        title passed to it as ``title=``).
    """
    from ..twr import plots

    suffix, note = "", ""
    if sample_time is not None:
        suffix = f"_Ts{sample_time:g}"
        note = f" (sampled, Ts = {sample_time:g} s"
        if delay:
            suffix += f"_delay{delay:g}"
            note += f", delay {delay:g} samples"
        note += ")"
    return {f"{stem}{suffix}.png": (getattr(plots, draw), title + note)
            for stem, (draw, title) in FIGURES.items()}


def format_summary(summary):
    """Return the summary of `tracking_summary` as readable lines."""
    import numpy as np

    settle = summary["settling_time"]
    band_cm = 100 * summary["band"]
    lines = [
        f"horizon: {summary['horizon']:.1f} s",
        *([f"sample time: {summary['sample_time']:g} s (digital controller)"]
          if "sample_time" in summary else []),
        f"final position error: {summary['final_position_error']:.3e} m",
        f"final heading error: {summary['final_heading_error']:.3e} rad",
        (f"position error stays under {band_cm:g} cm after t = {settle:.2f} s"
         if settle is not None else
         f"position error never stays under {band_cm:g} cm"),
    ]
    for name in ("K1", "K2"):
        if name in summary:
            rows = np.array2string(np.array(summary[name]), precision=4,
                                   suppress_small=True)
            lines.append(f"final {name}:\n{rows}")
    return "\n".join(lines)


def run(args):
    """Run the subcommand; return the exit code."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..twr import paper_scenario, simulate
    from ..twr.metrics import tracking_summary

    scenario = paper_scenario()
    check_horizon(args.horizon, scenario.output_spacing)
    out = figure_folder(args)
    response = simulate(scenario, horizon=args.horizon,
                        sample_time=args.sample_time,
                        delay=args.delay)
    written = []
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        for filename, (draw, title) in figure_names(
                args.sample_time, args.delay).items():
            fig = draw(response, title=title)
            fig.savefig(out / filename, dpi=120, bbox_inches="tight")
            plt.close(fig)
            written.append(str(out / filename))
    summary = tracking_summary(response)
    if args.sample_time is not None:
        summary["sample_time"] = args.sample_time
    summary["figures"] = written
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(format_summary(summary))
        if written:
            print("figures: " + ", ".join(written))
    return 0
