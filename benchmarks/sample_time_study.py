"""Regenerate the sample-time table and figure of docs/guide/digital.md.

    python benchmarks/sample_time_study.py [--out DIR]

Runs `twr.studies.sample_time_study()` on the paper scenario with the default
grid (1 ms to 0.5 s, about 3 minutes on one core), prints the markdown table
and the limits, and writes ``sample_time_study.md``, ``.csv`` (the whole
table) and ``.png`` into DIR (default ``benchmarks/results``).
"""

import argparse
import pathlib
import time

import matplotlib

matplotlib.use("Agg")

from mrac_control import twr  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(pathlib.Path(__file__).parent
                                             / "results"))
    args = parser.parse_args(argv)
    start = time.perf_counter()
    study = twr.studies.sample_time_study()
    elapsed = time.perf_counter() - start
    table = study.markdown()
    text = (f"{table}\n\nCell: IAE of the position error [m s]. Criterion: "
            f"{study.criterion}. Limits: {study.limits}. "
            f"({elapsed:.0f} s)\n")
    print(text)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sample_time_study.md").write_text(text)
    study.table.to_csv(out / "sample_time_study.csv", index=False)
    fig = twr.studies.plot_sample_time_study(study)
    fig.savefig(out / "sample_time_study.png", dpi=110, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
