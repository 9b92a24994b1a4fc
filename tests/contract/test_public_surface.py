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
which keeps the name for old code; 143 once every name had to serve a
user task: 39 result types, helpers of one function, tables and
aliases went back to their modules, `_public.MOVED`).
"""

import importlib

import pytest

from _public import MOVED, PUBLIC_MODULES, public_packages

#: Public names of each public package, as its ``__all__`` has them,
#: grouped by the user task each serves (the justification of the name;
#: result types, helpers of one function, tables and aliases stay in
#: their modules: `_public.MOVED`).
PUBLIC = {
    "mrac_control": [
        # design a reference model and check it (Lyapunov, matching)
        "reference_model", "lyapunov_matrix", "reference_model_report",
        "ideal_gains", "matched_reference_model", "MatchingWarning",
        # build an adaptive law, alone or around a plant
        "adaptive_law", "create_mrac_iosystem", "indirect_adaptive_law",
        "mit_rule_law", "l1_adaptive_law", "concurrent_learning",
        # give the law uncertainty features
        "rbf", "shl", "external_features", "custom_features",
        # make the law robust (and write a modification of one's own)
        "Modification", "sigma_modification", "e_modification",
        "projection", "dead_zone",
        # run any loop, guarded, and read what the run found out
        "simulate", "Guards", "ENGINES", "SimulationResponse",
        "DivergenceError", "MemoryBudgetError", "initial_state",
        "block_info",
        # read the adaptive gains and V along a response
        "gain_layout", "gain_trajectories", "lyapunov_function",
        # go digital: a sampled law, a plant under a sampled controller
        "discretize_law", "sampled_system",
        # see a loop: its blocks and signals, drawn and as data
        "draw_block_diagram", "connection_table"],
    "mrac_control.blocks": [],
    "mrac_control.cli": [
        # run mrac-twr from Python; document its options
        "build_parser", "main"],
    "mrac_control.design": [],
    "mrac_control.engine": [],
    "mrac_control.examples": [
        # reproduce the Rohrs counterexample and change its law
        "rohrs_gains", "rohrs_law", "rohrs_loop", "rohrs_summary",
        "simulate_rohrs", "stability_interval",
        # run the benchmarks of the MRAC family
        "astrom_lyapunov", "astrom_mit", "l1_benchmark",
        "mass_spring_damper", "satellite_spin", "wing_rock",
        "wing_rock_loop", "wing_rock_steps"],
    "mrac_control.kernel": [
        # write a block as compilable equations (every engine runs it)
        "Kernel", "kernel_of", "kernel_system", "Layout",
        "with_param_prefix"],
    "mrac_control.sim": [],
    "mrac_control.twr": [
        # model the robot and its posture error (eqs. 3-19)
        "unicycle", "posture_error", "error_dynamics", "linearized_plant",
        "twr_input_matrix",
        # a robot that differs from the model: wheels, limits, lag, noise
        "RobotOptions", "realistic_robot", "NoiseSignal", "CommandLimits",
        "DynamicOptions", "dynamic_robot", "dynamic_robot_a",
        "DynamicRobot", "InnerLoop",
        # choose a controller by name, or register one's own
        "CONTROLLERS", "register", "controller_blocks", "ControllerBlocks",
        # build a controller's law by hand
        "twr_adaptive_law", "velocity_command", "kanayama_law",
        "kanayama_i_law", "lqr_law", "lqi_law", "place_law",
        # set up a run: scenarios and earth-fixed trajectories
        "Scenario", "paper_scenario", "SCENARIOS", "get_scenario",
        "Trajectory", "straight_line", "circle", "figure_eight",
        "waypoint_path", "trajectory_scenario", "check_feasibility",
        # simulate it (continuous or digital), or build its loop
        "simulate", "simulate_linear", "build_loop", "tracking_loop",
        "time_points", "sampled_loop",
        # drive one's own robot with the sampled controller
        "TrackingController"],
    "mrac_control.twr.batch": [
        # many runs at once; one run on the fused loop
        "BatchResponse", "simulate_batch", "fused_loop", "simulate_fused"],
    "mrac_control.twr.control": [],
    "mrac_control.twr.metrics": [
        # judge a response
        "signal", "position_error", "heading_error", "true_position_error",
        "tracking_metrics", "settling_time", "tracking_summary",
        "tracking_error_stats"],
    "mrac_control.twr.models": [],
    "mrac_control.twr.physics": [
        # any robot on a physics engine (the physics layer's names)
        "caster_robot", "DriveGeometry", "engine_available", "HeldCommand",
        "husky", "PHYSICS_ENGINES", "PhysicsOptions", "Robot",
        "robot_geometry", "simulate_physics"],
    "mrac_control.twr.plots": [
        # draw the paper's figures and a realistic robot's
        "plot_gains", "plot_paths", "plot_postures", "plot_robot_paths",
        "plot_wheel_speeds"],
    "mrac_control.twr.studies": [
        # compare controllers on scenarios
        "compare", "run_comparison", "comparison_table", "markdown_table",
        "plot_error_overlay", "plot_path_overlay",
        # choose a sample time
        "sample_time_study", "plot_sample_time_study",
        # test controllers on robots unlike the design
        "uncertainty_study", "uncertainty_grid", "dynamic_grid",
        "uncertainty_table", "plot_uncertainty_study"],
    "mrac_control.twr.sweeps": [
        # grids and Monte Carlo draws; one row of a sweep as a scenario
        "monte_carlo", "sweep", "scenario_variant"],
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
TOTAL, MODULE_TOTAL = 143, 26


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


def test_moved_names_live_in_their_modules():
    # A name taken off a package's surface stays where it is defined.
    for old, module in MOVED.items():
        package, name = old.rsplit(".", 1)
        assert name not in importlib.import_module(package).__all__, old
        assert name in importlib.import_module(module).__all__, old
