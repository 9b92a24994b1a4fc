"""Run the physics study of docs/guide/physics.md and print its tables.

python docs/figures/make_physics_study.py [--workers 2] [--no-convergence]
    [--robots husky caster] [--engines bullet mujoco] [--controllers ...]
    [--inner none pi adaptive]

Every shipped robot x engine x controller x inner loop x case of
`physics_study`, 40 s each at 50 Hz, with the convergence check (each run
repeated at half the physics step; about 35 minutes on 2 cores). The rows
go to docs/figures/physics_study.csv, one robot and engine at a time (a
stopped run keeps what it finished); then the tables are printed in
Markdown: late max error per case for every configuration, the target per
case, the engines side by side, the learned against measured
efficiencies. With --starts, the start-dependence check instead: a few
configurations on the circle from each of three starts (docs/figures/
physics_starts.csv).
"""

import argparse
import math
import pathlib
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd

from mrac_control.twr.studies.physics_study import (STUDY_INNER_LOOPS,
                                                    physics_study,
                                                    side_by_side,
                                                    target_table)
from mrac_control.twr.studies.physics_study import _robot as \
    physics_study_robot

HERE = pathlib.Path(__file__).parent
CSV = HERE / "physics_study.csv"
STARTS_CSV = HERE / "physics_starts.csv"
#: The three starts of the start-dependence check (offsets from the
#: path's start, m, m, rad): 1 m to the right with the heading aligned,
#: the paper's start offset (A 0.2 m ahead and 1 m to the left of B,
#: turned 90 degrees), and the same position facing backwards.
STARTS = {"right": (0.0, -1.0, 0.0), "paper": (0.2, 1.0, math.pi / 2),
          "reversed": (0.2, 1.0, math.pi)}
#: The configurations of the start-dependence check.
START_CONFIGS = (("mrac_integral", "pi"), ("mrac_integral", "adaptive"),
                 ("mrac", "pi"), ("kanayama_i", "pi"))


def starts(robots, engines, workers):
    """Late errors of a few configurations from each start, on the circle."""
    frames = []
    with ProcessPoolExecutor(workers) as executor:
        for name, offset in STARTS.items():
            for controller, inner in START_CONFIGS:
                frames.append(physics_study(
                    robots, engines, [controller], ["circle"],
                    inner_loops=[inner], offset=offset, executor=executor,
                    progress=False).assign(start=name))
    table = pd.concat(frames, ignore_index=True)
    table.to_csv(STARTS_CSV, index=False)
    return table


def starts_only():
    return pd.read_csv(STARTS_CSV)


def start_table(table):
    """The late errors by start, and their spread (max / min - 1)."""
    wide = table.pivot_table(index=["robot", "engine", "controller",
                                    "inner_loop"], columns="start",
                             values=["late_error", "late_max_error"],
                             aggfunc="first", sort=False)
    out = []
    for value in ("late_error", "late_max_error"):
        part = wide[value][list(STARTS)]
        floored = np.maximum(part, 1e-3)      # under 1 mm counts as 1 mm
        spread = floored.max(axis=1) / floored.min(axis=1) - 1.0
        part = (100 * part).round(2)
        part["spread"] = (100 * spread).round(0).astype(int).astype(str) + " %"
        out.append(f"\n{value} [cm] by start\n")
        out.append(part.reset_index().to_markdown(index=False))
    return "\n".join(out)


def run(robots, engines, workers, convergence, controllers=None,
        inner_loops=STUDY_INNER_LOOPS):
    """Run the study's selection, replacing its rows in the CSV."""
    kept = []
    if CSV.exists():
        old = pd.read_csv(CSV)
        names = [physics_study_robot(robot).name for robot in robots]
        chosen = (old["robot"].isin(names) & old["engine"].isin(engines)
                  & old["inner_loop"].isin(inner_loops))
        if controllers is not None:
            chosen &= old["controller"].isin(controllers)
        kept = [old[~chosen]]
    frames = []
    with ProcessPoolExecutor(workers) as executor:
        for robot in robots:
            for engine in engines:
                frames.append(physics_study(
                    [robot], [engine], controllers, executor=executor,
                    inner_loops=inner_loops,
                    check_convergence=convergence))
                pd.concat(kept + frames).to_csv(CSV, index=False)
    return pd.concat(kept + frames, ignore_index=True)


def cm(value):
    return "-" if pd.isna(value) else f"{100 * value:.2f}"


def configurations(table):
    """Each MRAC configuration's error over the allowed one, case by case.

    The allowed error of a (robot, engine, case) is that of
    `target_table`; a configuration meets the target where its late max
    error is at most that (an unconverged or diverged run misses).
    """
    target = target_table(table).set_index(["robot", "engine", "case"])
    rows = []
    family = table[table["controller"].str.startswith("mrac")]
    for (controller, inner), group in family.groupby(
            ["controller", "inner_loop"], sort=False):
        ratios = []
        for _, row in group.iterrows():
            key = (row["robot"], row["engine"], row["case"])
            if key not in target.index:
                continue
            unconverged = (pd.notna(row["converged"])
                           and not bool(row["converged"]))
            bad = bool(row["diverged"]) or unconverged
            ratios.append(np.inf if bad else
                          row["late_max_error"] / target.loc[key, "allowed"])
        ratios = np.array(ratios)
        rows.append({"configuration": f"{controller}+{inner}",
                     "cases met": f"{int(np.sum(ratios <= 1))} of {ratios.size}",
                     "median ratio": float(np.median(ratios)),
                     "worst ratio": float(np.max(ratios))})
    return pd.DataFrame(rows).sort_values("median ratio")


def tables(table):
    """The study's tables in Markdown."""
    out = []
    table = table.copy()
    mark = table["converged"].eq(False).map({True: "~", False: ""})
    div = table["diverged"].map({True: "!", False: ""})
    table["cell"] = [f"{cm(v)}{m}{d}" for v, m, d in
                     zip(table["late_max_error"], mark, div)]
    for (robot, engine), group in table.groupby(["robot", "engine"],
                                                sort=False):
        wide = group.pivot_table(index=["controller", "inner_loop"],
                                 columns="case", values="cell",
                                 aggfunc="first", sort=False)
        out.append(f"\n### {robot} on {engine}: late max error [cm]\n")
        out.append(wide.reset_index().to_markdown(index=False))
    out.append("\n### The target per case\n")
    target = target_table(table)
    for column in ("static_error", "mrac_error", "allowed"):
        target[column] = target[column].map(cm)
    target["missed_by"] = target["missed_by"].map(lambda v: f"{v:.2f}")
    out.append(target.to_markdown(index=False))
    out.append("\n### Each MRAC-family configuration against the target, all cases\n")
    out.append(configurations(table).to_markdown(index=False))
    if table["engine"].nunique() > 1:
        wide = side_by_side(table)
        out.append("\n### Engines side by side\n")
        out.append(f"{int(wide['differs'].sum())} of {len(wide)} rows differ "
                   f"by more than 2x (errors under 1 mm count as 1 mm). By "
                   f"robot and inner loop, how many differ and which engine "
                   f"ends closer:\n")
        wide["closer"] = np.where(wide["bullet"] < wide["mujoco"], "bullet",
                                  "mujoco")
        summary = wide[wide["differs"]].groupby(
            ["robot", "inner_loop", "closer"]).size().unstack(fill_value=0)
        totals = wide.groupby(["robot", "inner_loop"]).size()
        summary["of"] = totals.reindex(summary.index)
        out.append(summary.reset_index().to_markdown(index=False))
        out.append("\nThe configurations of the target, both engines "
                   "[cm]:\n")
        chosen = wide[(wide["controller"].isin(["mrac_integral", "kanayama_i",
                                                "mrac"]))
                      & (wide["inner_loop"] == "pi")].copy()
        for column in ("bullet", "mujoco"):
            chosen[column] = chosen[column].map(cm)
        chosen["ratio"] = chosen["ratio"].map(lambda v: f"{v:.1f}")
        out.append(chosen.drop(columns=["differs"]).to_markdown(index=False))
    adaptive = table[table["inner_loop"] == "adaptive"]
    out.append("\n### Learned against measured turning efficiency\n")
    out.append(adaptive.pivot_table(
        index=["robot", "engine", "case"],
        values=["learned_efficiency", "measured_efficiency",
                "efficiency_tracking"], aggfunc="median").round(3)
        .reset_index().to_markdown(index=False))
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--robots", nargs="+", default=["husky", "caster"])
    parser.add_argument("--engines", nargs="+", default=["bullet", "mujoco"])
    parser.add_argument("--no-convergence", action="store_true")
    parser.add_argument("--controllers", nargs="+", default=None,
                        help="rerun only these, replacing their rows")
    parser.add_argument("--inner", nargs="+", default=list(STUDY_INNER_LOOPS),
                        help="rerun only these inner loops, replacing their "
                        "rows")
    parser.add_argument("--tables-only", action="store_true",
                        help="print the tables of the existing CSV")
    parser.add_argument("--starts", action="store_true",
                        help="the start-dependence check instead")
    args = parser.parse_args()
    if args.starts:
        print(start_table(starts_only() if args.tables_only else
                          starts(args.robots, args.engines, args.workers)))
        return
    table = (pd.read_csv(CSV) if args.tables_only else
             run(args.robots, args.engines, args.workers,
                 not args.no_convergence, args.controllers, args.inner))
    print(tables(table))


if __name__ == "__main__":
    main()
