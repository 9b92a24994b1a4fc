"""CPU cost of one physics run, per engine and robot.

    python benchmarks/physics_cost.py [--horizon 40] [--repeats 3]

A 40 s run at 50 Hz (Ts = 0.02 s) of Kanayama's law with integral
action and the PI inner loop on the 4 m circle at 0.8 of the robot's
speed limit, on each shipped robot in each engine installed, at the
engine's default physics step; prints the best and median CPU seconds
per run (`time.process_time`, which does not grow when other programs
share the cores) beside the open-loop yardstick of the same engine (the
same physics steps with a held command and no controller), so the
controller's share is visible. Writes the table to
``results/physics_cost.md`` next to this file.
"""

import argparse
import importlib.util
import pathlib
import platform
import statistics
import time

from mrac_control.twr.physics import (caster_robot, husky, robot_geometry,
                                      simulate_physics)
from mrac_control.twr.studies.physics_study import (STUDY_CASES,
                                                    study_trajectory)

HERE = pathlib.Path(__file__).parent


def cpu_per_run(controller, robot, engine, trajectory, horizon, repeats):
    """CPU seconds of each of `repeats` runs, and the physics step."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        run = simulate_physics(controller, trajectory, horizon, robot=robot,
                               engine=engine, sample_time=0.02,
                               inner_loop="pi" if isinstance(controller, str)
                               else None)
        times.append(time.process_time() - start)
    return times, run.info["time_step"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizon", type=float, default=40.0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    from mrac_control.twr.bullet import HeldCommand

    engines = [e for e, module in (("bullet", "pybullet"),
                                   ("mujoco", "mujoco"))
               if importlib.util.find_spec(module)]
    lines = ["| engine | robot | physics step [ms] | controller | best CPU s "
             "| median CPU s |", "|---|---|---:|---|---:|---:|"]
    for engine in engines:
        for robot in (husky(), caster_robot()):
            geometry = robot_geometry(robot, engine=engine)
            trajectory = study_trajectory(STUDY_CASES["circle"],
                                          geometry.max_speed)
            for label, controller in (
                    ("kanayama_i + PI", "kanayama_i"),
                    ("held command (yardstick)",
                     HeldCommand(0.8 * geometry.max_speed, 0.0))):
                times, step = cpu_per_run(controller, robot, engine,
                                          trajectory, args.horizon,
                                          args.repeats)
                lines.append(f"| {engine} | {robot.name} | {1e3 * step:.3g} "
                             f"| {label} | {min(times):.3f} | "
                             f"{statistics.median(times):.3f} |")
                print(lines[-1], flush=True)
    header = (f"{args.horizon:g} s at 50 Hz, {args.repeats} repeats, "
              f"{platform.processor() or platform.machine()}, "
              f"python {platform.python_version()}")
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "physics_cost.md").write_text(
        header + "\n\n" + "\n".join(lines) + "\n")
    print(header)


if __name__ == "__main__":
    main()
