"""``mrac-twr sweep``: Monte Carlo over initial postures."""

import argparse
import json
import math

from .options import positive_float, positive_int

__all__ = ["add_parser", "run", "distribution", "QUANTILES", "HELP"]

#: The subcommand's line in ``mrac-twr --help``.
HELP = "Monte Carlo over initial postures of the paper's scenario"

#: Quantiles printed for each distribution.
QUANTILES = (0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0)


def _seed(text):
    """Parse a seed (an integer >= 0) for argparse."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def add_parser(subparsers):
    """Add the ``sweep`` subcommand."""
    parser = subparsers.add_parser(
        "sweep", help=HELP,
        description="Draw N initial postures of robot A around the paper's "
                    "(up to 1 m off in x and y, up to 90 deg off in "
                    "heading, uniform), simulate them all with the batch "
                    "engine and print the distribution of the settling "
                    "time and of the final position error, and the runs "
                    "per second.")
    parser.add_argument("--n", type=positive_int, required=True,
                        help="number of runs")
    parser.add_argument("--seed", type=_seed, default=None,
                        help="seed of the random draws (default: fresh)")
    parser.add_argument("--horizon", type=positive_float, default=None,
                        metavar="SECONDS", help="horizon (default 30 s)")
    parser.add_argument("--band", type=positive_float, default=0.05,
                        metavar="METRES",
                        help="settling band of the position error "
                             "(default 0.05)")
    parser.add_argument("--json", action="store_true",
                        help="print the summary as JSON")
    return parser


def distribution(values):
    """Return the `QUANTILES` of the finite values as a dict.

    All values are None when there is no finite value.
    """
    import numpy as np

    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return {f"q{round(100 * q):02d}": None for q in QUANTILES}
    return {f"q{round(100 * q):02d}": float(np.quantile(values, q))
            for q in QUANTILES}


def _summary(frame, args):
    settled = frame["settled"].to_numpy()
    return {
        "n": int(len(frame)), "seed": args.seed,
        "horizon": frame.attrs["horizon"],
        "band": frame.attrs["band"], "engine": frame.attrs["engine"],
        "runs_per_second": frame.attrs["runs_per_second"],
        "settled": int(settled.sum()),
        "settling_time": distribution(frame["settling_time"][settled]),
        "final_position": distribution(frame["final_position"]),
    }


def _row(name, unit, quantiles):
    cells = ["-" if v is None else f"{v:.4g}" for v in quantiles.values()]
    return f"{name:<22}" + "".join(f"{cell:>10}" for cell in cells) + f"  {unit}"


def run(args):
    """Run the subcommand; return the exit code."""
    from ..twr.sweeps import monte_carlo

    frame = monte_carlo(args.n, seed=args.seed, horizon=args.horizon,
                        band=args.band,
                        progress=False if args.json else None)
    summary = _summary(frame, args)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    header = f"{'':<22}" + "".join(f"{'q' + format(round(100 * q), '02d'):>10}"
                                   for q in QUANTILES)
    band_cm = 100 * summary["band"]
    print(f"Monte Carlo: {summary['n']} runs of the paper scenario, "
          f"horizon {summary['horizon']:g} s, seed {summary['seed']}")
    print(header)
    print(_row("settling time", "s", summary["settling_time"]))
    print(_row("final position error", "m", summary["final_position"]))
    print(f"settled (error stays under {band_cm:g} cm): "
          f"{summary['settled']} of {summary['n']}")
    rate = summary["runs_per_second"]
    print(f"{rate:.0f} runs/s" if math.isfinite(rate) else "runs/s: -",
          f"(engine {summary['engine']})")
    return 0
