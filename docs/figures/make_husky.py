"""Draw docs/figures/husky_*.png and print the Husky table of docs/guide/physics.md.

python docs/figures/make_husky.py (from the repository root; needs the bullet extra,
about 12 minutes on 2 busy cores: the realistic robot's sampled runs are the slow part).
"""
from concurrent.futures import ProcessPoolExecutor

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from mrac_control import twr
from mrac_control.twr.studies.husky import (fit_husky_options, husky_efficiency,
                                         husky_prediction, plot_husky_efficiency)
from mrac_control.twr.bullet import HuskyOptions, simulate_bullet

CIRCLE = twr.circle(radius=4.0, speed=0.8)
CONTROLLERS = ["kanayama", "place", "mrac_matched_bias", "lqi", "lqr", "mrac"]


def run(case):
    name, unwrap = case
    response = simulate_bullet(name, CIRCLE, horizon=40.0, offset=(0.0, -1.0, 0.0),
                               robot=HuskyOptions(unwrap_heading=unwrap))
    d = np.hypot(response.outputs["x_e"], response.outputs["y_e"])
    late = response.time >= 30.0
    # a response holds its controller and trajectory (closures): not picklable
    path = tuple(np.asarray(v) for v in (response.time, response.outputs["x_a_true"],
                                         response.outputs["y_a_true"], d))
    return name, unwrap, float(d[late].mean()), path


def predict(case):
    name, options = case
    return husky_prediction((name,), CIRCLE, 40.0, options=options, offset=(0.0, -1.0, 0.0))


if __name__ == "__main__":
    with ProcessPoolExecutor(2) as pool:
        table = husky_efficiency(headings=np.linspace(0, np.pi / 2, 8, endpoint=False),
                                 executor=pool)
        runs = list(pool.map(run, [(n, u) for n in CONTROLLERS for u in (True, False)]))
        fitted = fit_husky_options(table)
        model = {frame["controller"][0]: frame.iloc[0]
                 for frame in pool.map(predict, [(n, fitted) for n in CONTROLLERS])}
    plot_husky_efficiency(table).savefig("docs/figures/husky_efficiency.png", dpi=100)
    eta = table["turning_efficiency"]
    print(f"turning efficiency: {eta.min():.3f} .. {eta.max():.3f}, mean {eta.mean():.3f}")
    print("fitted slip:", fitted.slip)
    print("| controller | Husky, heading unwrapped [m] | Husky, heading wrapped [m] "
          "| realistic robot, fitted slip [m] |")
    print("|:---|---:|---:|---:|")
    late = {(n, u): e for n, u, e, _ in runs}
    for name in CONTROLLERS:
        assert abs(model[name]["bullet_late_error"] - late[name, False]) < 1e-12  # deterministic
        print(f"| {name} | {late[name, True]:.3f} | {late[name, False]:.3f} "
              f"| {model[name]['model_late_error']:.3f} |")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    axes[0].plot(*CIRCLE.position(np.linspace(0, CIRCLE.duration, 200)), "k--",
                 label="reference")
    for name, unwrap, _, (time, x, y, d) in runs:
        if unwrap and name in ("kanayama", "mrac", "lqr"):
            axes[0].plot(x, y, lw=1, label=name)
            axes[1].semilogy(time, d, lw=1, label=name)
    axes[0].set_aspect("equal")
    axes[0].set_xlabel("x [m]")
    axes[0].set_ylabel("y [m]")
    axes[0].legend(fontsize=8)
    axes[1].set_xlabel("t [s]")
    axes[1].set_ylabel("position error [m]")
    axes[1].grid(True, which="both", alpha=0.3)
    fig.suptitle("Bullet Husky on the 4 m circle at 0.8 m/s, started 1 m off (Ts = 0.02 s)")
    fig.tight_layout()
    fig.savefig("docs/figures/husky_circle.png", dpi=100)
