"""Convergence of MuJoCo's physics step, and its cost, per shipped robot.

    python benchmarks/mujoco_step.py [--steps 2 1 0.5 0.25 0.125] [--cone pyramidal]
        [--integrator implicitfast] [--servo 0.01] [--horizon 3]

Open loop, from rest on the ground, each robot is given a held command
for `horizon` seconds: straight at 0.8 of its speed limit, an arc (0.5
of the speed limit, 0.3 of the turn-rate limit) and a turn in place at
0.5 of the turn-rate limit. For each physics step (ms) the script prints
the distance travelled (m) and the yaw turned (rad), and the change
from the step twice as long: converged where it is below 20 % or
0.1 cm (0.001 rad for a yaw). Then the CPU seconds of a 40 s run at
50 Hz (`time.process_time`, steps in batches of one sample).

With ``--closed-loop SECONDS``, also the late max error (cm, over the
last quarter) of `simulate_physics` runs on the 4 m circle at 0.8 of
the speed limit, per controller and inner loop, per step.
"""

import argparse
import math
import time

import numpy as np

from mrac_control.twr.physics.mujoco_world import MujocoWorld
from mrac_control.twr.physics.robot import caster_robot, husky

CASES = {"straight": (0.8, 0.0), "arc": (0.5, 0.3), "turn": (0.0, 0.5)}


def open_loop(robot, world_class, time_step, case, horizon):
    """Distance (m) and yaw turned (rad) after `horizon` s of a command."""
    with world_class(robot, time_step=time_step) as world:
        g = world.geometry
        speed, rate = CASES[case]
        u, r = speed * g.max_speed, rate * g.max_turn_rate
        b, R = g.track_width, g.wheel_radius
        world.drive((u + b * r / 2) / R, (u - b * r / 2) / R)
        start = world.state()
        yaw, previous = 0.0, start[2]
        per_sample = round(0.02 / time_step)
        for _ in range(round(horizon / 0.02)):
            world.step(per_sample)
            now = world.state()
            yaw += math.remainder(now[2] - previous, 2 * math.pi)
            previous = now[2]
        return float(np.hypot(*(now[:2] - start[:2]))), yaw


def cpu_40s(robot, world_class, time_step):
    """CPU seconds of 40 s at 50 Hz: 2000 samples, a command each."""
    start = time.process_time()
    with world_class(robot, time_step=time_step) as world:
        per_sample = round(0.02 / time_step)
        for k in range(2000):
            world.drive(3.0 + math.sin(0.01 * k), 3.0)
            world.step(per_sample)
            world.state()
    return time.process_time() - start


def changed(new, old, floor):
    """Relative change from the longer step, or None where below `floor`."""
    if abs(new - old) <= floor:
        return None
    return abs(new - old) / max(abs(old), 1e-12)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=float, nargs="+",
                        default=[2.0, 1.0, 0.5, 0.25, 0.125])
    parser.add_argument("--cone", default=MujocoWorld.CONE)
    parser.add_argument("--integrator", default=MujocoWorld.INTEGRATOR)
    parser.add_argument("--servo", type=float,
                        default=MujocoWorld.SERVO_SPEED_ERROR)
    parser.add_argument("--horizon", type=float, default=3.0)
    parser.add_argument("--closed-loop", type=float, default=0.0)
    args = parser.parse_args()
    world_class = type("World", (MujocoWorld,), {
        "CONE": args.cone, "INTEGRATOR": args.integrator,
        "SERVO_SPEED_ERROR": args.servo})
    print(f"cone {args.cone}, integrator {args.integrator}, servo "
          f"saturating at {args.servo:g} of top speed, {args.horizon} s")
    print("| robot | case | step ms | distance m | change | yaw rad | "
          "change | CPU s / 40 s run |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for robot in (husky(), caster_robot()):
        for case in CASES:
            last = None
            for step_ms in args.steps:
                dt = step_ms / 1000
                dist, yaw = open_loop(robot, world_class, dt, case,
                                      args.horizon)
                cpu = cpu_40s(robot, world_class, dt) if case == "arc" else None
                text = []
                for value, index, floor in ((dist, 0, 0.001), (yaw, 1, 0.001)):
                    c = None if last is None else changed(value, last[index],
                                                          floor)
                    text.append("-" if last is None else
                                "ok" if c is None else
                                f"{100 * c:.0f} %" + (" ok" if c < 0.2 else ""))
                print(f"| {robot.name} | {case} | {step_ms:g} | {dist:.4f} | "
                      f"{text[0]} | {yaw:.4f} | {text[1]} | "
                      f"{'' if cpu is None else f'{cpu:.2f}'} |", flush=True)
                last = (dist, yaw)
    if args.closed_loop:
        closed_loop(world_class, args.steps, args.closed_loop)


def late_max_error(world_class, robot, controller, inner, step, horizon):
    """Late max error (cm) of a run on the circle at a physics step."""
    from mrac_control.twr.physics import run
    from mrac_control.twr.studies.physics_study import (STUDY_CASES,
                                                        study_trajectory)
    saved = run.engine_world
    run.engine_world = lambda engine: world_class
    try:
        with world_class(robot, ground=False) as world:
            max_speed = world.geometry.max_speed
        response = run.simulate_physics(
            controller, study_trajectory(STUDY_CASES["circle"], max_speed),
            horizon, robot=robot, engine="mujoco", sample_time=0.02,
            inner_loop=inner, options=run.PhysicsOptions(time_step=step))
    finally:
        run.engine_world = saved
    error = np.hypot(response.outputs[list(response.output_labels).index(
        "x_e")], response.outputs[list(response.output_labels).index("y_e")])
    return 100 * float(np.max(error[3 * len(error) // 4:]))


def closed_loop(world_class, steps, horizon):
    print(f"\nlate max error (cm) over the last quarter of {horizon:g} s, "
          f"circle of 4 m at 0.8 of the speed limit")
    print("| robot | controller | inner loop | " + " | ".join(
        f"{s:g} ms" for s in steps) + " |")
    print("|---|---|---|" + "---:|" * len(steps))
    for robot in (husky(), caster_robot()):
        for controller, inner in (("kanayama_i", "pi"), ("mrac", None),
                                  ("mrac", "pi")):
            errors = [late_max_error(world_class, robot, controller, inner,
                                     s / 1000, horizon) for s in steps]
            text = [f"{errors[0]:.2f}"]
            for old, new in zip(errors, errors[1:]):
                ok = abs(new - old) <= 0.1 or abs(new - old) <= 0.2 * old
                text.append(f"{new:.2f}" + ("" if ok else " (!)"))
            print(f"| {robot.name} | {controller} | {inner} | "
                  + " | ".join(text) + " |", flush=True)


if __name__ == "__main__":
    main()
