"""Figures of tracking responses.

The paths of robots A and B, the posture error, the adaptive gains
(`plot_paths`, `plot_postures`, `plot_gains`), and for a realistic
robot the true and measured paths and the wheel speeds against their
limit. The studies draw their own figures (`mrac_control.twr.studies`).
"""

from .responses import plot_gains as plot_gains
from .responses import plot_paths as plot_paths
from .responses import plot_postures as plot_postures
from .robot import plot_robot_paths as plot_robot_paths
from .robot import plot_wheel_speeds as plot_wheel_speeds

__all__ = ["plot_paths", "plot_postures", "plot_gains", "plot_robot_paths",
           "plot_wheel_speeds"]
