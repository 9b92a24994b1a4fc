"""The names the subcommands offer, as plain tuples.

The registries they come from (`mrac_control.twr.SCENARIOS`,
`mrac_control.twr.CONTROLLERS`, the studies' grids) import
python-control, so ``--help`` and an argument error would wait seconds
for them; the parsers read these copies instead, and a test checks that
each copy equals its registry, so a newly registered name is not left
out.
"""

__all__ = ["SCENARIOS", "CONTROLLERS", "DEFAULT_SCENARIOS",
           "DEFAULT_CONTROLLERS", "UNCERTAINTY_CASES", "DYNAMIC_CASES",
           "HUSKY_CONTROLLERS", "HUSKY_TRAJECTORIES", "HUSKY_INNER_LOOPS",
           "PHYSICS_ENGINES", "STUDY_ROBOTS", "STUDY_CASES"]

#: ``sorted(mrac_control.twr.SCENARIOS)``.
SCENARIOS = ("circle_far", "circle_reversed", "line", "paper")
#: ``sorted(mrac_control.twr.CONTROLLERS)``.
CONTROLLERS = ("kanayama", "kanayama_i", "lqi", "lqr", "mrac", "mrac_bias",
               "mrac_feedforward", "mrac_integral", "mrac_matched",
               "mrac_matched_bias", "mrac_saturation", "place")
#: `mrac_control.twr.studies.comparison.DEFAULT_SCENARIOS`.
DEFAULT_SCENARIOS = ("paper", "line", "circle_far", "circle_reversed")
#: `mrac_control.twr.studies.comparison.DEFAULT_CONTROLLERS`.
DEFAULT_CONTROLLERS = ("mrac", "lqr", "place", "kanayama")
#: The cases of `mrac_control.twr.studies.uncertainty.uncertainty_grid()`.
UNCERTAINTY_CASES = (
    "nominal", "slip_u=0.3", "slip_u=0.5", "slip_u=0.8", "slip_u=1.2",
    "slip_u=1.5", "slip_r=0.3", "slip_r=0.5", "slip_r=0.8", "slip_r=1.2",
    "slip_r=1.5", "radius R/L=1.05/0.95", "radius R/L=1.1/0.9",
    "step slip 0.5 @ 10", "step bias 0.1 @ 10")
#: The cases of `mrac_control.twr.studies.uncertainty.dynamic_grid()`.
DYNAMIC_CASES = tuple(
    f"{inner} {case}" for inner in ("pi", "mrac")
    for case in ("nominal", "mass=0.5x", "mass=2x", "mass=3x",
                 "inertia=0.5x", "inertia=2x", "inertia=3x",
                 "payload 3x @ 10"))
#: `mrac_control.twr.studies.husky_study.HUSKY_CONTROLLERS`.
HUSKY_CONTROLLERS = ("mrac", "lqr", "place", "kanayama", "lqi", "kanayama_i",
                     "mrac_bias", "mrac_feedforward", "mrac_matched",
                     "mrac_matched_bias", "mrac_integral")
#: The names of `mrac_control.twr.studies.husky_study.HUSKY_TRAJECTORIES`.
HUSKY_TRAJECTORIES = ("circle", "figure-eight")
#: `mrac_control.twr.studies.husky_study.HUSKY_INNER_LOOPS`.
HUSKY_INNER_LOOPS = ("none", "pi", "adaptive")
#: The keys of `mrac_control.twr.physics.PHYSICS_ENGINES`.
PHYSICS_ENGINES = ("bullet", "mujoco")
#: `mrac_control.twr.studies.physics_study.STUDY_ROBOTS`.
STUDY_ROBOTS = ("husky", "caster")
#: The keys of `mrac_control.twr.studies.physics_study.STUDY_CASES`.
STUDY_CASES = ("circle", "circle-cw", "figure-eight", "payload",
               "friction-halved", "noise", "sample-time-0.05")
