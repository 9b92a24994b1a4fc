"""Two-wheeled robot (TWR) trajectory tracking with MRAC.

Layer 4 of mrac_control: the robot kinematics (paper eqs. 3-8), the
body-frame posture error (eq. 13), its nonlinear and linearised dynamics
(eqs. 15, 19), the tracking loop, the scenarios and their simulation;
the digital (sampled) loop (`simulate_sampled`, ``simulate(...,
sample_time=Ts)``) and `TrackingController`, the sampled controller
stepped by a robot's own loop. Controllers by name (`CONTROLLERS`): the
paper's MRAC and its variants with uncertainty features or an
LQR-matched reference model (`adaptive_variants`), the LQR,
pole-placement and Kanayama baselines, and LQI and Kanayama with
integral action (`integral`).
"""

from .control.antiwindup import saturation_deficit as saturation_deficit
from .control.adaptive_variants import mrac_bias_controller as mrac_bias_controller
from .control.adaptive_variants import (
    mrac_feedforward_controller as mrac_feedforward_controller)
from .control.adaptive_variants import (
    mrac_matched_bias_controller as mrac_matched_bias_controller)
from .control.adaptive_variants import (
    mrac_matched_controller as mrac_matched_controller)
from .control.baselines import kanayama_law as kanayama_law
from .control.baselines import lqr_law as lqr_law
from .control.baselines import place_law as place_law
from .control.command import velocity_command as velocity_command
from .control.registry import CONTROLLERS as CONTROLLERS
from .control.registry import ControllerBlocks as ControllerBlocks
from .control.registry import controller_blocks as controller_blocks
from .control.registry import kanayama_controller as kanayama_controller
from .control.registry import kanayama_i_controller as kanayama_i_controller
from .control.registry import lqi_controller as lqi_controller
from .control.registry import lqr_controller as lqr_controller
from .control.registry import place_controller as place_controller
from .control.registry import (saturation_aware_controller as
                          saturation_aware_controller)
from .control.registry import mrac_controller as mrac_controller
from .models.dynamic import DynamicOptions as DynamicOptions
from .models.dynamic import dynamic_robot as dynamic_robot
from .models.cascade import DYNAMIC_OUTPUTS as DYNAMIC_OUTPUTS
from .models.cascade import INNER_LOOPS as INNER_LOOPS
from .models.cascade import DynamicRobot as DynamicRobot
from .models.cascade import dynamic_robot_a as dynamic_robot_a
from .models.dynamic import velocity_pi as velocity_pi
from .models.velocity_mrac import velocity_mrac as velocity_mrac
from .feasibility import Feasibility as Feasibility
from .feasibility import Violation as Violation
from .feasibility import check_feasibility as check_feasibility
from .guards import DEFAULT_VELOCITY_BOUND as DEFAULT_VELOCITY_BOUND
from .guards import DEFAULT_WINDUP_FACTOR as DEFAULT_WINDUP_FACTOR
from .guards import velocity_bounds as velocity_bounds
from .control.integral import kanayama_i_law as kanayama_i_law
from .control.integral import lqi_law as lqi_law
from .models.kinematics import unicycle as unicycle
from .loop import CONTROL_OUTPUTS as CONTROL_OUTPUTS
from .loop import TRACKING_OUTPUTS as TRACKING_OUTPUTS
from .loop import tracking_loop as tracking_loop
from .loop import twr_adaptive_law as twr_adaptive_law
from .models.noise import NoiseSignal as NoiseSignal
from .models.posture import body_frame_error as body_frame_error
from .models.posture import error_dynamics as error_dynamics
from .models.posture import linearized_plant as linearized_plant
from .models.posture import posture_error as posture_error
from .models.posture import twr_input_matrix as twr_input_matrix
from .models.posture import wrap_angle as wrap_angle
from .models.robot import ROBOT_OUTPUTS as ROBOT_OUTPUTS
from .models.robot import RobotOptions as RobotOptions
from .models.robot import realistic_robot as realistic_robot
from .sampled import SampledLoop as SampledLoop
from .sampled import digital_controller as digital_controller
from .sampled import sampled_loop as sampled_loop
from .sampled import simulate_sampled as simulate_sampled
from .scenario import Scenario as Scenario
from .stepping import TrackingController as TrackingController
from .scenario import paper_scenario as paper_scenario
from .scenarios import SCENARIOS as SCENARIOS
from .scenarios import circle_far_scenario as circle_far_scenario
from .scenarios import circle_reversed_scenario as circle_reversed_scenario
from .scenarios import get_scenario as get_scenario
from .scenarios import line_scenario as line_scenario
from .simulate import build_loop as build_loop
from .simulate import simulate as simulate
from .simulate import simulate_linear as simulate_linear
from .simulate import time_points as time_points
from .trajectories import Trajectory as Trajectory
from .trajectories import circle as circle
from .trajectories import figure_eight as figure_eight
from .trajectories import straight_line as straight_line
from .trajectories import waypoint_path as waypoint_path
from .trajectory_scenario import trajectory_scenario as trajectory_scenario
from .models.wheels import body_velocities as body_velocities
from .models.wheels import saturate_wheel_speeds as saturate_wheel_speeds
from .models.wheels import wheel_speeds as wheel_speeds

from .models.limits import CommandLimits as CommandLimits
from .models.limits import HUSKY_LIMITS as HUSKY_LIMITS
from .models.limits import limited_command as limited_command
from .control.inner_loop import InnerLoop as InnerLoop
from .control.inner_loop import velocity_pi_loop as velocity_pi_loop
from .control.inner_loop import velocity_adaptive_loop as velocity_adaptive_loop

__all__ = [
    "saturation_deficit", "saturation_aware_controller",
    "velocity_command", "CONTROLLERS", "ControllerBlocks",
    "controller_blocks", "mrac_controller", "unicycle", "CONTROL_OUTPUTS",
    "TRACKING_OUTPUTS", "tracking_loop", "twr_adaptive_law",
    "body_frame_error", "error_dynamics", "linearized_plant",
    "posture_error", "twr_input_matrix", "wrap_angle", "Scenario",
    "paper_scenario", "build_loop", "simulate", "simulate_linear",
    "time_points",
    "kanayama_law", "lqr_law", "place_law", "kanayama_controller",
    "lqr_controller", "place_controller", "SCENARIOS",
    "circle_far_scenario", "circle_reversed_scenario", "get_scenario",
    "line_scenario",
    "Feasibility", "Violation", "check_feasibility", "NoiseSignal",
    "ROBOT_OUTPUTS", "RobotOptions", "realistic_robot", "Trajectory",
    "circle", "figure_eight", "straight_line", "waypoint_path",
    "trajectory_scenario", "body_velocities", "saturate_wheel_speeds",
    "wheel_speeds", "SampledLoop", "sampled_loop", "simulate_sampled",
    "digital_controller", "TrackingController",
    "DEFAULT_VELOCITY_BOUND", "DEFAULT_WINDUP_FACTOR", "velocity_bounds",
    "mrac_bias_controller", "mrac_feedforward_controller",
    "mrac_matched_controller", "mrac_matched_bias_controller",
    "lqi_controller", "kanayama_i_controller", "lqi_law", "kanayama_i_law",
    "DynamicOptions", "dynamic_robot", "dynamic_robot_a", "velocity_pi",
    "velocity_mrac", "DynamicRobot", "DYNAMIC_OUTPUTS", "INNER_LOOPS",
    "CommandLimits", "HUSKY_LIMITS", "limited_command", "InnerLoop",
    "velocity_pi_loop", "velocity_adaptive_loop",
]
