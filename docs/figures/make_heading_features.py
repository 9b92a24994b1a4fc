"""The adaptive inner loop's heading features on the Bullet Husky.

python docs/figures/make_heading_features.py [--workers 2]

Each controller with the adaptive inner loop of one gain, one harmonic
and two harmonics in the measured heading, on the circle and the figure
eight of the physics study (40 s at 50 Hz, 1 m to the right, the
Husky's limits); prints the late mean error [cm] (and late max on the
circle) as the table of docs/guide/physics.md, "Learning what varies".
"""

import argparse
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from mrac_control.twr.control.inner_loop import InnerLoop
from mrac_control.twr.physics import husky, simulate_physics
from mrac_control.twr.studies.physics_cases import (STUDY_CASES,
                                                    study_trajectory)
from mrac_control.twr.studies.physics_study import physics_metrics

CONTROLLERS = ("kanayama_i", "place", "lqi", "mrac_matched", "mrac_bias",
               "mrac_feedforward", "lqr", "mrac", "mrac_integral")
HARMONICS = (0, 1, 2)
CASES = ("circle", "figure-eight")


def run(spec):
    controller, harmonics, case = spec
    robot = husky()
    response = simulate_physics(
        controller, study_trajectory(STUDY_CASES[case], robot.max_speed),
        40.0, robot=robot, offset=(0.0, -1.0, 0.0),
        inner_loop=InnerLoop("adaptive", {"harmonics": harmonics}))
    metrics = physics_metrics(response)
    return metrics["late_error"], metrics["late_max_error"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    specs = [(c, h, case) for c in CONTROLLERS for h in HARMONICS
             for case in CASES]
    with ProcessPoolExecutor(args.workers) as executor:
        rows = dict(zip(specs, executor.map(run, specs)))
    print("| controller | one gain | harmonics 1 | harmonics 2 |")
    print("|:---|---:|---:|---:|")
    for c in CONTROLLERS:
        cells = [" / ".join(f"{100 * rows[c, h, case][0]:.2f}"
                            for case in CASES) for h in HARMONICS]
        print(f"| {c} | " + " | ".join(cells) + " |")
    print("\nlate max on the circle [cm]:")
    for c in CONTROLLERS:
        print(c, " -> ".join(f"{100 * rows[c, h, 'circle'][1]:.2f}"
                             for h in HARMONICS))


if __name__ == "__main__":
    main()
