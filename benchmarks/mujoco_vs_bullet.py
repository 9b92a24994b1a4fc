"""The Husky's open-loop efficiencies on MuJoCo and on Bullet.

    python benchmarks/mujoco_vs_bullet.py [--seconds 8]

For held commands (u, r) (a fraction of the Husky's limits), each engine
runs the Husky from rest for `seconds`; after 1 s the measured forward
speed u and yaw rate r of every 20 ms sample are divided by the command
(forward efficiency u / u_cmd, turning efficiency r / r_cmd) and
grouped by the heading modulo 90 degrees, in four 22.5-degree bins:
Bullet clamps friction separately along two directions fixed to the
world's axes, so its turning efficiency depends on the heading. MuJoCo's
plane contacts have world-fixed tangents too (their pyramidal cone is
anisotropic in principle), yet measured it shows no such dependence.
Prints the mean over all samples and the bins' means.
"""

import argparse
import math

import numpy as np

from mrac_control.twr.physics.engines import engine_world
from mrac_control.twr.physics.robot import husky

COMMANDS = [(0.0, 0.5), (0.0, 0.25), (0.5, 0.25), (0.5, 0.1), (0.8, 0.05)]


def efficiencies(engine, u_cmd, r_cmd, seconds):
    """Samples of (heading, u / u_cmd, r / r_cmd) after 1 s."""
    rows = []
    with engine_world(engine)(husky()) as world:
        g = world.geometry
        u, r = u_cmd * g.max_speed, r_cmd * g.max_turn_rate
        b, R = g.track_width, g.wheel_radius
        world.drive((u + b * r / 2) / R, (u - b * r / 2) / R)
        per_sample = max(1, round(0.02 / world.time_step))
        for k in range(round(seconds / 0.02)):
            world.step(per_sample)
            s = world.state()
            if k >= 50:
                rows.append((s[2], s[3] / u if u else math.nan,
                             s[4] / r if r else math.nan))
    return np.array(rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=8.0)
    args = parser.parse_args()
    print("| command (u, r) / limits | engine | u/u_cmd | r/r_cmd | r/r_cmd "
          "by heading mod 90 deg (0-22, 22-45, 45-67, 67-90) |")
    print("|---|---|---:|---:|---|")
    for u_cmd, r_cmd in COMMANDS:
        for engine in ("bullet", "mujoco"):
            rows = efficiencies(engine, u_cmd, r_cmd, args.seconds)
            bins = (np.degrees(rows[:, 0]) % 90 // 22.5).astype(int)
            by_heading = [np.mean(rows[bins == i, 2]) if np.any(bins == i)
                          else math.nan for i in range(4)]
            print(f"| ({u_cmd}, {r_cmd}) | {engine} | "
                  f"{np.nanmean(rows[:, 1]) if u_cmd else math.nan:.3f} | "
                  f"{np.nanmean(rows[:, 2]):.3f} | "
                  + ", ".join(f"{v:.2f}" for v in by_heading) + " |",
                  flush=True)


if __name__ == "__main__":
    main()
