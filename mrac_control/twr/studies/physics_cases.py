"""The cases of the physics study: paths scaled to a robot, and events.

A `StudyCase` is a path (a circle either way round or a figure eight,
sized to the robot's own speed limit by `study_trajectory`) and what
happens on it: a payload, a change of friction during the run, noise on
what the controller measures, a coarser sample time. `STUDY_CASES` holds
those of `mrac_control.twr.studies.physics_study.physics_study`.
"""

import dataclasses

import numpy as np

from ..._validation import as_positive_scalar, as_vector, lookup
from ..trajectories import circle, figure_eight

__all__ = ["StudyCase", "STUDY_CASES", "study_trajectory"]


@dataclasses.dataclass(frozen=True)
class StudyCase:
    """One case of `physics_study`: a path and what happens on it.

    The paths are scaled to the robot's limits, not to one robot: the
    circle (radius 4 m) at 0.8 of the robot's speed limit, the figure
    eight (half-sizes 4 m x 2 m) with its period chosen so that its peak
    speed is 0.889 of the limit (40 s at 1 m/s, the Husky's).

    Parameters
    ----------
    path : {'circle', 'figure-eight'}
        The reference path.
    clockwise : bool
        The circle's direction (default counter-clockwise).
    payload : float
        Mass added to the base, as a fraction of the robot's mass (>= 0).
    payload_kg : dict
        Per robot name, a payload in kg instead of the fraction (the
        study's payload case puts 40 kg on the Husky, 30 % elsewhere).
    friction_factor : float or None
        Multiply the wheel-ground friction by this at `friction_time`
        (a fraction of the horizon); None, no change.
    friction_time : float
        When the friction changes, as a fraction of the horizon, in
        (0, 1). Default 0.5.
    noise : tuple of 3 floats
        Standard deviations of white noise on the measured position (m),
        heading (rad) and body velocities (m/s and rad/s), >= 0.
    sample_time : float or None
        The controllers' sample time (s); None, the study's.
    """

    path: str = "circle"
    clockwise: bool = False
    payload: float = 0.0
    payload_kg: dict = dataclasses.field(default_factory=dict)
    friction_factor: float = None
    friction_time: float = 0.5
    noise: tuple = (0.0, 0.0, 0.0)
    sample_time: float = None

    def __post_init__(self):
        lookup(dict.fromkeys(("circle", "figure-eight")), self.path, "path")
        if not isinstance(self.clockwise, bool):
            raise TypeError(f"clockwise: expected a bool, got "
                            f"{type(self.clockwise).__name__}")
        as_positive_scalar(self.payload, "payload", allow_zero=True)
        for name, kg in self.payload_kg.items():
            as_positive_scalar(kg, f"payload_kg[{name!r}]", allow_zero=True)
        if self.friction_factor is not None:
            as_positive_scalar(self.friction_factor, "friction_factor")
        time = as_positive_scalar(self.friction_time, "friction_time")
        if not time < 1.0:
            raise ValueError(f"friction_time: a fraction of the horizon in "
                             f"(0, 1), got {time}")
        noise = as_vector(self.noise, "noise", 3)
        if np.any(noise < 0):
            raise ValueError(f"noise: standard deviations must be >= 0, "
                             f"got {noise.tolist()}")
        if self.sample_time is not None:
            as_positive_scalar(self.sample_time, "sample_time")

    def payload_of(self, robot_name, mass):
        """Return the payload (kg) of this case on a robot of `mass` kg."""
        if robot_name in self.payload_kg:
            return float(self.payload_kg[robot_name])
        return float(self.payload) * float(mass)


#: The cases of the study: both directions of a circle, a figure eight,
#: a payload (+40 kg on the Husky, +30 % of the mass elsewhere), the
#: friction halved mid-run, noise on the measured posture (1 cm, 0.01
#: rad) and velocities (0.01 m/s, 0.01 rad/s), and a 0.05 s sample time.
STUDY_CASES = {
    "circle": StudyCase(),
    "circle-cw": StudyCase(clockwise=True),
    "figure-eight": StudyCase(path="figure-eight"),
    "payload": StudyCase(payload=0.3, payload_kg={"husky": 40.0}),
    "friction-halved": StudyCase(friction_factor=0.5),
    "noise": StudyCase(noise=(0.01, 0.01, 0.01)),
    "sample-time-0.05": StudyCase(sample_time=0.05),
}

def study_trajectory(case, max_speed):
    """Return the `Trajectory` of a case on a robot of speed limit `max_speed`.

    Parameters
    ----------
    case : StudyCase
    max_speed : float
        The robot's forward-speed limit (m/s), > 0.

    Returns
    -------
    Trajectory
        The circle of radius 4 m at 0.8 `max_speed`, or the figure eight
        of half-sizes 4 m x 2 m and period 40 s / `max_speed` (in m/s).
    """
    max_speed = as_positive_scalar(max_speed, "max_speed")
    if case.path == "circle":
        return circle(radius=4.0, speed=0.8 * max_speed,
                      clockwise=case.clockwise)
    return figure_eight(half_width=4.0, half_height=2.0,
                        period=40.0 / max_speed)
