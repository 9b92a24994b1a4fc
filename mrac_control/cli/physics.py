"""``mrac-twr physics``: the controllers on physics robots (Bullet, MuJoCo)."""

import json
import os
import sys

from .compare import _records
from .options import check_horizon, positive_float, positive_int

__all__ = ["add_parser", "run", "HELP"]

#: The subcommand's line in ``mrac-twr --help``.
HELP = ("run controllers on physics robots: the Husky, a caster robot or "
        "your own URDF/MJCF, in Bullet or MuJoCo (extras 'bullet', 'mujoco')")


#: ``--hold-gains`` choices, as `CommandLimits`'s ``hold_gains``.
HOLD_GAINS = {"off": False, "all": True, "outward": "outward"}


def add_parser(subparsers):
    """Add the ``physics`` subcommand (its choices: the study's names)."""
    from .names import (HUSKY_CONTROLLERS, HUSKY_INNER_LOOPS,
                        PHYSICS_ENGINES, STUDY_CASES, STUDY_ROBOTS)

    parser = subparsers.add_parser(
        "physics", help=HELP,
        description="Drive differential-drive robots in physics engines "
                    "with each controller, each inner loop and each case, "
                    "every run built for and clipped to the robot's own "
                    "limits and started 1 m off, and print the table of "
                    "late mean and max position error (last quarter), IAE, "
                    "fraction of samples at a limit, tilt, flips and the "
                    "learned and measured turning efficiency. Robots: the "
                    "shipped ones by name (--robot) or a model file of "
                    "your own (--robot-file, URDF or MJCF: its wheel joints, "
                    "radius and track are found from the model). Engines "
                    "need their extras: pip install \"mrac_control[bullet]\""
                    " or \"mrac_control[mujoco]\" (from a clone: pip install "
                    "\".[bullet]\").")
    parser.add_argument("--robot", action="extend", nargs="+",
                        choices=STUDY_ROBOTS, metavar="NAME",
                        help="shipped robot(s): husky (Clearpath's Husky, "
                             "pybullet_data), caster (two wheels and a "
                             "caster); default husky unless --robot-file")
    parser.add_argument("--robot-file", action="append", default=[],
                        metavar="PATH", dest="robot_file",
                        help="a robot of your own: a URDF (.urdf) or MJCF "
                             "(.xml) file (repeatable)")
    parser.add_argument("--max-speed", type=positive_float, default=None,
                        metavar="M/S", dest="max_speed",
                        help="speed limit of --robot-file robots whose "
                             "model gives no joint velocity limit")
    parser.add_argument("--max-turn-rate", type=positive_float, default=None,
                        metavar="RAD/S", dest="max_turn_rate",
                        help="turn-rate limit of --robot-file robots "
                             "(default from the wheel-speed limit)")
    parser.add_argument("--motor-torque", type=positive_float, default=None,
                        metavar="NM", dest="motor_torque",
                        help="wheel torque limit of --robot-file robots "
                             "whose model gives no joint effort limit")
    parser.add_argument("--engine", action="extend", nargs="+",
                        choices=PHYSICS_ENGINES, metavar="NAME",
                        help="physics engine(s): bullet, mujoco (default "
                             "bullet); the simulator of the robot, not one "
                             "of the integration engines (python, "
                             "generated, ...) of mc.simulate")
    parser.add_argument("--controller", action="extend", nargs="+",
                        choices=HUSKY_CONTROLLERS, metavar="NAME",
                        help="controller(s) (default all: "
                             f"{', '.join(HUSKY_CONTROLLERS)})")
    parser.add_argument("--inner", action="extend", nargs="+",
                        choices=HUSKY_INNER_LOOPS, metavar="LOOP",
                        help="inner velocity loop(s): none, pi, adaptive "
                             "(default none)")
    parser.add_argument("--case", action="extend", nargs="+",
                        choices=STUDY_CASES, metavar="CASE",
                        help="case(s): " + ", ".join(STUDY_CASES)
                             + " (default circle)")
    parser.add_argument("--horizon", type=positive_float, default=40.0,
                        metavar="SECONDS", help="horizon (default 40)")
    parser.add_argument("--sample-time", type=positive_float, default=0.02,
                        metavar="SECONDS", dest="sample_time",
                        help="sample time of the controllers (default 0.02)")
    parser.add_argument("--check-convergence", action="store_true",
                        dest="check_convergence",
                        help="repeat each run at half the physics step and "
                             "say whether it converged (twice the cost)")
    parser.add_argument("--hold-gains", choices=sorted(HOLD_GAINS),
                        default="off", dest="hold_gains",
                        help="what the MRAC laws' gains do while their "
                             "demand is clipped: adapt (off, the default), "
                             "stop (all), or stop only against pushing "
                             "the demand further out (outward)")
    parser.add_argument("--workers", type=positive_int, default=1,
                        metavar="N",
                        help="processes to run on (default 1)")
    parser.add_argument("--json", action="store_true",
                        help="print the table as JSON records")
    return parser


def _robots(args):
    """The study's robots: names, and a description per --robot-file."""
    from ..twr.physics import Robot

    robots = list(dict.fromkeys(args.robot or ([] if args.robot_file
                                               else ["husky"])))
    for path in args.robot_file:
        if not os.path.isfile(path):
            raise ValueError(f"--robot-file: no such file {path!r}")
        robots.append(Robot(os.path.abspath(path), max_speed=args.max_speed,
                            max_turn_rate=args.max_turn_rate,
                            motor_torque=args.motor_torque,
                            name=os.path.splitext(os.path.basename(path))[0]))
    if not args.robot_file and any(
            v is not None for v in (args.max_speed, args.max_turn_rate,
                                    args.motor_torque)):
        raise ValueError("--max-speed, --max-turn-rate, --motor-torque: "
                         "only for a --robot-file robot (a shipped robot "
                         "has its own)")
    return robots


def run(args):
    """Run the subcommand; return the exit code."""
    from ..twr.physics import engine_available
    from ..twr.studies.physics_study import STUDY_COLUMNS, physics_study

    engines = tuple(dict.fromkeys(args.engine or ("bullet",)))
    for engine in engines:
        problem = engine_available(engine)
        if problem:
            print(f"mrac-twr physics: error: {problem}", file=sys.stderr)
            return 2
    check_horizon(args.horizon, args.sample_time)
    robots = _robots(args)
    executor = None
    if args.workers > 1:
        from concurrent.futures import ProcessPoolExecutor
        executor = ProcessPoolExecutor(args.workers)
    try:
        frame = physics_study(
            robots, engines,
            None if not args.controller else tuple(dict.fromkeys(args.controller)),
            tuple(dict.fromkeys(args.case or ("circle",))), args.horizon,
            inner_loops=tuple(dict.fromkeys(args.inner or ("none",))),
            sample_time=args.sample_time,
            check_convergence=args.check_convergence, executor=executor,
            design_limits={"hold_gains": HOLD_GAINS[args.hold_gains]},
            progress=True)
    finally:
        if executor is not None:
            executor.shutdown()
    if args.json:
        print(json.dumps({"horizon": args.horizon,
                          "sample_time": args.sample_time,
                          "rows": _records(frame)}, indent=2))
        return 0
    from ..twr.studies.comparison import markdown_table

    columns = [c for c in STUDY_COLUMNS if c != "cpu_time"
               and not (c in ("converged", "late_max_error_half_step")
                        and not args.check_convergence)]
    print(markdown_table(frame, columns=columns))
    print("\nlate_error, late_max_error: mean and largest position error over "
          "the last quarter [m]; iae [m s]; at_limit: fraction of samples at "
          "or beyond the robot's limits; max_tilt [rad]; learned/measured_"
          "efficiency: the adaptive inner loop's Lambda_r and the measured "
          "turn rate over the applied one, last quarter; time_step: the "
          "physics step [s]")
    return 0
