"""Two-wheeled robot (TWR) trajectory tracking with MRAC.

The robot application on top of the generic MRAC layers, in sub-layers:
the robots (`models`: the kinematics of paper eqs. 3-8, the body-frame
posture error of eq. 13 and its dynamics, eqs. 15 and 19, the realistic
and the dynamic robot A, command limits), the controllers by name
(`control`: `CONTROLLERS`, each controller module adding itself with
`register`; `controller_blocks` builds one), then the tracking loop,
the scenarios and trajectories, their simulation (`simulate`, also of
the digital loop with ``simulate(..., sample_time=Ts)``, whose plant
and controller `sampled_loop` builds; `TrackingController` for a
robot's own loop). This
namespace re-exports the names of these layers. On top of them, the
subnamespaces, each imported on its first use (``twr.batch``):

- `mrac_control.twr.metrics` -- signals and metrics of a response;
- `mrac_control.twr.plots` -- figures of responses;
- `mrac_control.twr.batch` -- many runs at once on the generated loop,
  and the fused loop;
- `mrac_control.twr.sweeps` -- parameter grids and Monte Carlo draws;
- `mrac_control.twr.studies` -- the comparison, sample-time and
  uncertainty studies (the Husky ones, which need pybullet, in
  `mrac_control.twr.studies.husky` and ``husky_study``).
"""

from .models.kinematics import unicycle as unicycle
from .models.posture import error_dynamics as error_dynamics
from .models.posture import linearized_plant as linearized_plant
from .models.posture import posture_error as posture_error
from .models.posture import twr_input_matrix as twr_input_matrix
from .models.noise import NoiseSignal as NoiseSignal
from .models.robot import RobotOptions as RobotOptions
from .models.robot import realistic_robot as realistic_robot
from .models.dynamic import DynamicOptions as DynamicOptions
from .models.dynamic import dynamic_robot as dynamic_robot
from .models.cascade import DynamicRobot as DynamicRobot
from .models.cascade import dynamic_robot_a as dynamic_robot_a
from .models.limits import CommandLimits as CommandLimits
from .control.registry import CONTROLLERS as CONTROLLERS
from .control.registry import controller_blocks as controller_blocks
from .control.registry import register as register
from .control.controller_blocks import ControllerBlocks as ControllerBlocks
from .control.command import velocity_command as velocity_command
from .control.mrac import twr_adaptive_law as twr_adaptive_law
from .control.baselines import kanayama_law as kanayama_law
from .control.baselines import lqr_law as lqr_law
from .control.baselines import place_law as place_law
from .control.integral import kanayama_i_law as kanayama_i_law
from .control.integral import lqi_law as lqi_law
from .control.inner_loop import InnerLoop as InnerLoop
from .loop import tracking_loop as tracking_loop
from .scenario import Scenario as Scenario
from .scenario import paper_scenario as paper_scenario
from .scenarios import SCENARIOS as SCENARIOS
from .scenarios import get_scenario as get_scenario
from .trajectories import Trajectory as Trajectory
from .trajectories import circle as circle
from .trajectories import figure_eight as figure_eight
from .trajectories import straight_line as straight_line
from .trajectories import waypoint_path as waypoint_path
from .trajectory_scenario import trajectory_scenario as trajectory_scenario
from .feasibility import check_feasibility as check_feasibility
from .simulate import build_loop as build_loop
from .simulate import simulate as _simulate_one
from .simulate import simulate_linear as simulate_linear
from .simulate import time_points as time_points
from .sampled import sampled_loop as sampled_loop
from .stepping import TrackingController as TrackingController

import functools as _functools
import importlib as _importlib


@_functools.wraps(_simulate_one)
def simulate(scenario, *args, **kwargs):
    # many scenarios go to the batch, imported on first use
    if isinstance(scenario, (list, tuple)):
        from .batch.many import simulate_many
        return simulate_many(scenario, *args, **kwargs)
    return _simulate_one(scenario, *args, **kwargs)


#: The subnamespaces (``twr.batch.simulate_batch``), each imported on its
#: first use (PEP 562): pandas, the batch engine and the figures load
#: only when asked for.
SUBNAMESPACES = ("metrics", "plots", "batch", "sweeps", "studies")

__all__ = [
    # robots and posture error
    "unicycle", "posture_error", "error_dynamics", "linearized_plant",
    "twr_input_matrix", "RobotOptions", "realistic_robot", "NoiseSignal",
    "DynamicOptions", "dynamic_robot", "dynamic_robot_a", "DynamicRobot",
    "CommandLimits",
    # controllers
    "CONTROLLERS", "register", "controller_blocks", "ControllerBlocks",
    "velocity_command", "twr_adaptive_law", "lqr_law", "place_law",
    "kanayama_law", "lqi_law", "kanayama_i_law", "InnerLoop",
    # loop, scenarios, trajectories, simulation
    "tracking_loop", "Scenario", "paper_scenario", "SCENARIOS", "get_scenario",
    "Trajectory", "straight_line", "circle", "figure_eight", "waypoint_path",
    "trajectory_scenario", "check_feasibility", "build_loop", "simulate",
    "simulate_linear", "time_points", "sampled_loop", "TrackingController",
]


def __getattr__(name):
    if name in SUBNAMESPACES:
        return _importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(SUBNAMESPACES))
