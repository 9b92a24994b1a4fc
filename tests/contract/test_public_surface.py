"""The public surface, name by name: a new public name is a decision.

`PUBLIC` lists the ``__all__`` of every public package
(`tests/_public.public_packages`) and `PUBLIC_MODULES` that of the
modules with a page of their own (the Bullet ones). Adding, removing or
renaming a public name fails here until the list says so; the totals
record the size of the surface (214 package names before the robot
application moved into ``twr/``, 174 after, 170 once `simulate` took
the loop entry points and the kernel its `Layout`, 171 once the sampled
loop became a mode of `simulate`: `sampled_response` gave way to the
`sampled_system` factory and the `SampledSystem` it returns, 172 with
`block_info`, 182 with `mrac_control.twr.physics`, any robot on a physics
engine; its `HeldCommand` moved there from ``mrac_control.twr.bullet``,
which keeps the name for old code).
"""

import importlib

import pytest

from _public import PUBLIC_MODULES, public_packages

#: Public names of each public package, as its ``__all__`` has them.
PUBLIC = {
    "mrac_control": [
        "adaptive_law", "block_info", "check_matching", "concurrent_learning",
        "ConcurrentLearning",
        "connection_table", "create_mrac_iosystem", "custom_features",
        "dead_zone", "DISCRETIZATIONS", "discretize_law",
        "DivergenceError", "draw_block_diagram", "e_modification",
        "ENGINES", "external_features", "Features", "gain_labels",
        "gain_layout", "gain_trajectories", "Guards", "HistoryStack", "ideal_gains", "IdealGains",
        "indirect_adaptive_law", "initial_state", "l1_adaptive_law",
        "lyapunov_function", "lyapunov_matrix",
        "matched_reference_model", "MatchedModel", "MatchingWarning",
        "MemoryBudgetError", "mit_rule_law", "Modification",
        "pack_gains", "projection", "rbf",
        "reference_model", "reference_model_report",
        "ReferenceModelReport", "sampled_system", "SampledSystem", "shl",
        "SHLFeatures", "sigma_modification", "simulate",
        "SimulationResponse", "unpack_gains"],
    "mrac_control.blocks": [],
    "mrac_control.cli": [
        "build_parser", "main"],
    "mrac_control.design": [],
    "mrac_control.engine": [],
    "mrac_control.examples": [
        "astrom_lyapunov", "astrom_mit", "BenchmarkSummary",
        "l1_benchmark", "mass_spring_damper", "rohrs_gains",
        "rohrs_input", "rohrs_law", "rohrs_loop", "rohrs_plant",
        "rohrs_reference", "rohrs_reference_model", "rohrs_summary",
        "satellite_spin", "simulate_rohrs", "stability_interval",
        "wing_rock", "wing_rock_loop", "wing_rock_steps"],
    "mrac_control.kernel": [
        "Kernel", "kernel_of", "kernel_system", "Layout",
        "with_param_prefix"],
    "mrac_control.sim": [],
    "mrac_control.twr": [
        "body_frame_error", "body_velocities", "build_loop",
        "check_feasibility", "circle", "circle_far_scenario",
        "circle_reversed_scenario", "CommandLimits",
        "controller_blocks", "ControllerBlocks", "CONTROLLERS",
        "digital_controller", "dynamic_robot", "dynamic_robot_a",
        "DynamicOptions", "DynamicRobot", "error_dynamics",
        "Feasibility", "figure_eight", "get_scenario", "InnerLoop",
        "kanayama_i_law", "kanayama_law", "limited_command",
        "line_scenario", "linearized_plant", "lqi_law", "lqr_law",
        "NoiseSignal", "paper_scenario", "place_law", "posture_error",
        "realistic_robot", "register", "RobotOptions", "sampled_loop",
        "SampledLoop", "saturate_wheel_speeds", "saturation_deficit",
        "Scenario", "SCENARIOS", "simulate", "simulate_linear",
        "simulate_sampled", "straight_line", "time_points",
        "tracking_loop", "TrackingController", "Trajectory",
        "trajectory_scenario", "twr_adaptive_law", "twr_input_matrix",
        "unicycle", "velocity_adaptive_loop", "velocity_command",
        "velocity_mrac", "velocity_pi", "velocity_pi_loop",
        "Violation", "waypoint_path", "wheel_speeds", "wrap_angle"],
    "mrac_control.twr.batch": [
        "BatchResponse", "fused_loop", "simulate_batch",
        "simulate_fused"],
    "mrac_control.twr.control": [],
    "mrac_control.twr.metrics": [
        "heading_error", "metrics_from_arrays", "position_error",
        "settling_time", "signal", "tracking_error_stats",
        "tracking_metrics", "tracking_summary", "true_position_error"],
    "mrac_control.twr.models": [],
    "mrac_control.twr.physics": [
        "caster_robot", "DriveGeometry", "engine_available", "HeldCommand",
        "husky", "PHYSICS_ENGINES", "PhysicsOptions", "Robot",
        "robot_geometry", "simulate_physics"],
    "mrac_control.twr.plots": [
        "plot_gains", "plot_paths", "plot_postures",
        "plot_robot_paths", "plot_wheel_speeds"],
    "mrac_control.twr.studies": [
        "compare", "comparison_table", "dynamic_grid",
        "markdown_table", "plot_error_overlay", "plot_path_overlay",
        "plot_sample_time_study", "plot_uncertainty_study",
        "run_comparison", "sample_time_study", "SampleTimeStudy",
        "uncertainty_grid", "uncertainty_study", "uncertainty_table"],
    "mrac_control.twr.sweeps": [
        "monte_carlo", "scenario_variant", "sweep"],
}

#: Public names of the modules with their own API page.
MODULES = {
    "mrac_control.twr.bullet": [
        "BULLET_OUTPUTS", "DEMAND_BOUND",
        "husky_geometry", "HuskyGeometry", "HuskyOptions",
        "simulate_bullet"],
    "mrac_control.twr.studies.husky": [
        "EFFICIENCY_COLUMNS", "fit_husky_options", "husky_efficiency",
        "husky_prediction", "plot_husky_efficiency",
        "PREDICTION_COLUMNS"],
    "mrac_control.twr.studies.husky_study": [
        "EFFICIENCY_MIN_TURN", "HUSKY_CONTROLLERS",
        "HUSKY_INNER_LOOPS", "husky_metrics", "husky_study",
        "HUSKY_TRAJECTORIES", "STUDY_COLUMNS"],
    "mrac_control.twr.studies.physics_study": [
        "physics_metrics", "physics_study", "side_by_side", "STUDY_CASES",
        "study_trajectory", "StudyCase", "target_table"],
}

#: Number of public names of the packages, and of the modules.
TOTAL, MODULE_TOTAL = 182, 26


@pytest.mark.parametrize("package", public_packages(),
                         ids=lambda package: package.__name__)
def test_public_names_of_each_package_are_the_listed_ones(package):
    assert sorted(package.__all__) == sorted(PUBLIC[package.__name__])
    assert len(set(package.__all__)) == len(package.__all__)


@pytest.mark.parametrize("name", PUBLIC_MODULES)
def test_public_names_of_each_module_are_the_listed_ones(name):
    pytest.importorskip("pybullet")
    module = importlib.import_module(name)
    assert sorted(module.__all__) == sorted(MODULES[name])


def test_every_public_package_is_listed():
    assert [package.__name__ for package in public_packages()] == list(PUBLIC)
    assert list(PUBLIC_MODULES) == list(MODULES)


def test_the_totals():
    assert sum(len(package.__all__) for package in public_packages()) == TOTAL
    assert sum(map(len, PUBLIC.values())) == TOTAL
    assert sum(map(len, MODULES.values())) == MODULE_TOTAL
