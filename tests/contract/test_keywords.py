"""Every public callable rejects an unknown keyword with a TypeError.

python-control's habit (``control/tests/kwargs_test.py``): a misspelt
keyword that is silently ignored is a bug the user never sees. Every
public function, factory and class of the package (the ``__all__`` of
`mrac_control` and of its public subpackages, and the names that left
it for their defining module, `_public.MOVED`), and every public method
of those classes that takes ``**kwargs``, is called here with its
minimal arguments plus ``not_a_keyword=1``:

- a callable with an explicit signature raises Python's own TypeError
  (``... unexpected keyword argument 'not_a_keyword'``), and so do the
  ``replace`` methods (through `dataclasses.replace`);
- one that takes ``**kwargs`` and passes them on must check them itself
  (`mrac_control._validation.check_system_keywords`/`check_keywords`),
  so its message starts with the keyword, as every argument error of the
  package does (``not_a_keyword: unknown keyword of adaptive_law; ...``).

`ARGS` holds the minimal arguments of each callable; a public callable
missing from it fails `test_every_public_callable_has_a_row`, so a new
name is covered as soon as it is exported.
"""

import functools
import inspect

import numpy as np
import pytest

from _public import moved_objects, public_packages

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr import physics

KEY = "not_a_keyword"
EYE2, EYE3 = np.eye(2), np.eye(3)


def _takes_kwargs(func):
    try:
        parameters = inspect.signature(func).parameters.values()
    except (TypeError, ValueError):       # builtin signature
        return False
    return any(par.kind is par.VAR_KEYWORD for par in parameters)


def public_callables():
    """Qualified name -> object, each object once (first export wins).

    The packages' ``__all__``, then the names that left it for their
    defining module (`_public.MOVED`), by that module's name.
    """
    exported = [(f"{package.__name__}.{name}", getattr(package, name))
                for package in public_packages() for name in package.__all__]
    found, seen = {}, set()
    for qualified, obj in [*exported, *moved_objects().items()]:
        if not callable(obj) or id(obj) in seen:
            continue
        seen.add(id(obj))
        found[qualified] = obj
        if not inspect.isclass(obj):
            continue
        for attr, member in vars(obj).items():
            if (not attr.startswith("_") and inspect.isfunction(member)
                    and _takes_kwargs(member)):
                found[f"{qualified}.{attr}"] = member
    return found


def a(*args, **kwargs):
    """One row of `ARGS`: the positional and keyword arguments."""
    return args, kwargs


@functools.cache
def scenario():
    return twr.paper_scenario()


@functools.cache
def response():
    """A short paper run (for the functions that read a response)."""
    return twr.simulate(scenario(), horizon=0.2)


@functools.cache
def law():
    return mc.adaptive_law(EYE2, EYE2)


@functools.cache
def mrac_loop():
    """The DC motor of the README under MRAC (a closed loop)."""
    return mc.create_mrac_iosystem(
        _motor(), mc.reference_model([[0.0, 1.0], [-4.0, -4.0]],
                                     [[0.0], [4.0]]))[1]


def _motor():
    import control as ct
    return ct.ss([[0.0, 1.0], [0.0, -1.0]], [[0.0], [16.0]], EYE2,
                 np.zeros((2, 1)), inputs=["u[0]"],
                 outputs=["x[0]", "x[1]"], name="motor")


P = "mrac_control."
T, E, C = P + "twr.", P + "examples.", P + "cli."
M, PL, S = T + "metrics.", T + "plots.", T + "studies."
B, SW = T + "batch.", T + "sweeps."
K = P + "kernel."
PH = P + "twr.physics."

#: Minimal arguments of every public callable (lambdas: built on use).
ARGS = {
    # --- layer 1 --------------------------------------------------------
    P + "adaptive_law": lambda: a(EYE2, EYE2),
    "mrac_control.blocks.gain_packing.gain_labels": lambda: a(2, 2, 2),
    P + "gain_trajectories": lambda: a(response()),
    "mrac_control.blocks.gain_packing.pack_gains":
        lambda: a(np.eye(2, 3), np.eye(2, 3)),
    "mrac_control.blocks.gain_packing.unpack_gains": lambda: a(np.zeros(12), 2, 3, 3),
    P + "lyapunov_function": lambda: a(response(), EYE2, EYE2, EYE2, EYE2),
    P + "create_mrac_iosystem": lambda: a(
        _motor(), mc.reference_model([[0.0, 1.0], [-4.0, -4.0]],
                                     [[0.0], [4.0]])),
    P + "initial_state": lambda: a(law()),
    P + "block_info": lambda: a(law()),
    P + "lyapunov_matrix": lambda: a(-EYE2, EYE2),
    P + "reference_model": lambda: a(-EYE2, EYE2),
    "mrac_control.design.matching.IdealGains":
        lambda: a(EYE2, EYE2, EYE2, EYE2, (), (), True, 1e-9),
    "mrac_control.design.matching.MatchedModel": lambda: a(None, EYE2, EYE2),
    "mrac_control.design.matching.check_matching":
        lambda: a(-EYE2, EYE2, -EYE2, EYE2),
    P + "ideal_gains": lambda: a(-EYE2, EYE2, -EYE2, EYE2),
    P + "matched_reference_model": lambda: a(_motor(), poles=[-1.0, -2.0]),
    "mrac_control.design.report.ReferenceModelReport":
        lambda: a(*([EYE2] * 8), 1.0, 1.0),
    P + "reference_model_report": lambda: a(mc.reference_model(-EYE2, EYE2)),
    P + "DivergenceError": lambda: a("diverged", time=1.0, signal="x"),
    P + "MemoryBudgetError": lambda: a("n: too big", 2.0, 1.0),
    P + "simulate": lambda: a(mrac_loop(), [0.0, 1.0]),
    P + "Guards": lambda: a(),
    P + "SimulationResponse": lambda: a([0.0, 1.0], [0.0, 1.0], None,
                                        [0.0, 0.0]),
    P + "SimulationResponse.replace": lambda: a(response()),
    P + "gain_layout": lambda: a(law()),
    P + "Modification": lambda: a(),
    P + "dead_zone": lambda: a(0.1),
    P + "e_modification": lambda: a(0.1),
    P + "projection": lambda: a(10.0),
    P + "sigma_modification": lambda: a(0.1),
    P + "discretize_law": lambda: a(law(), 0.1),
    P + "sampled_system": lambda: a(None, None),
    "mrac_control.sim.sampled.SampledSystem":
        lambda: a(None, None, 0.1, 0.0, None, "loop"),
    "mrac_control.blocks.features.Features": lambda: a("external", 1),
    P + "rbf": lambda: a([[0.0, 0.0]], 1.0),
    P + "external_features": lambda: a(1),
    P + "custom_features": lambda: a(lambda x: x, 2),
    P + "indirect_adaptive_law": lambda: a(-EYE2, EYE2, A_0=-EYE2,
                                           B_0=EYE2),
    P + "mit_rule_law": lambda: a(1.0),
    "mrac_control.blocks.concurrent.ConcurrentLearning":
        lambda: a(10, 0.1, 1.0, 0.01),
    "mrac_control.blocks.concurrent.HistoryStack": lambda: a(10, 2, 2),
    P + "concurrent_learning": lambda: a(),
    P + "l1_adaptive_law": lambda: a(-EYE2, EYE2),
    P + "shl": lambda: a(3),
    "mrac_control.blocks.shl.SHLFeatures": lambda: a("shl", 3),
    # --- twr --------------------------------------------------------------
    "mrac_control.twr.control.antiwindup.saturation_deficit":
        lambda: a(0.1, 0.4),
    T + "velocity_command": lambda: a(),
    T + "ControllerBlocks": lambda: a([], {}),
    T + "controller_blocks": lambda: a("mrac", scenario()),
    T + "register": lambda: a("mrac", twr.CONTROLLERS["mrac"]),
    T + "unicycle": lambda: a(),
    T + "tracking_loop": lambda: a(twr.kanayama_law()),
    T + "twr_adaptive_law": lambda: a(EYE3),
    "mrac_control.twr.models.posture.body_frame_error":
        lambda: a((0.0, 0.0, 0.0), (1.0, 0.0, 0.0)),
    T + "error_dynamics": lambda: a(),
    T + "linearized_plant": lambda: a(2.0, 0.5),
    T + "posture_error": lambda: a(),
    T + "twr_input_matrix": lambda: a(),
    "mrac_control.twr.models.posture.wrap_angle": lambda: a(4.0),
    T + "Scenario": lambda: a(),
    T + "Scenario.replace": lambda: a(scenario(), horizon=1.0),
    T + "paper_scenario": lambda: a(),
    T + "build_loop": lambda: a(scenario()),
    T + "simulate": lambda: a(scenario()),
    T + "simulate_linear": lambda: a(scenario()),
    T + "time_points": lambda: a(scenario()),
    T + "kanayama_law": lambda: a(),
    T + "lqr_law": lambda: a(2.0, 0.5),
    T + "place_law": lambda: a(2.0, 0.5, [-1.0, -2.0, -3.0]),
    "mrac_control.twr.scenarios.circle_far_scenario": lambda: a(),
    "mrac_control.twr.scenarios.circle_reversed_scenario": lambda: a(),
    T + "get_scenario": lambda: a("paper"),
    "mrac_control.twr.scenarios.line_scenario": lambda: a(),
    "mrac_control.twr.feasibility.Feasibility":
        lambda: a(True, (), {}, {}, np.zeros(2)),
    "mrac_control.twr.feasibility.Violation":
        lambda: a("speed", 0.0, 1.0, (0, 0), (1, 0), 2.0, 0.5, 1.0),
    T + "check_feasibility": lambda: a(twr.circle()),
    T + "NoiseSignal": lambda: a(0.1, 0.1),
    T + "RobotOptions": lambda: a(),
    T + "RobotOptions.replace": lambda: a(twr.RobotOptions(), slip=0.5),
    T + "realistic_robot": lambda: a(),
    T + "Trajectory": lambda: a(lambda t: (t, 0 * t), 10.0),
    T + "circle": lambda: a(),
    T + "figure_eight": lambda: a(),
    T + "straight_line": lambda: a(),
    T + "waypoint_path": lambda: a([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]),
    T + "trajectory_scenario": lambda: a(twr.circle()),
    "mrac_control.twr.models.wheels.body_velocities":
        lambda: a(1.0, 1.0, 0.1, 0.4),
    "mrac_control.twr.models.wheels.saturate_wheel_speeds":
        lambda: a(1.0, 1.0, 0.5),
    "mrac_control.twr.models.wheels.wheel_speeds":
        lambda: a(1.0, 0.5, 0.1, 0.4),
    "mrac_control.twr.sampled.SampledLoop":
        lambda: a(None, None, np.zeros(1), np.zeros(1), ()),
    T + "sampled_loop": lambda: a(scenario(), 0.1),
    "mrac_control.twr.sampled.simulate_sampled":
        lambda: a(scenario(), sample_time=0.1),
    "mrac_control.twr.sampled.digital_controller": lambda: a([law()], 0.1),
    T + "TrackingController": lambda: a(scenario(), 0.1),
    T + "lqi_law": lambda: a(2.0, 0.5),
    T + "kanayama_i_law": lambda: a(),
    T + "DynamicOptions": lambda: a(),
    T + "dynamic_robot": lambda: a(),
    T + "dynamic_robot_a": lambda: a(),
    "mrac_control.twr.models.dynamic.velocity_pi": lambda: a(),
    "mrac_control.twr.models.velocity_mrac.velocity_mrac": lambda: a(),
    T + "DynamicRobot": lambda: a(),
    T + "DynamicRobot.replace": lambda: a(twr.DynamicRobot()),
    T + "CommandLimits": lambda: a(1.0, 2.0),
    "mrac_control.twr.models.limits.limited_command":
        lambda: a(twr.CommandLimits(1.0, 2.0)),
    T + "InnerLoop": lambda: a("pi"),
    "mrac_control.twr.control.inner_loop.velocity_pi_loop": lambda: a(),
    "mrac_control.twr.control.inner_adaptive.velocity_adaptive_loop":
        lambda: a(),
    # --- twr.metrics, twr.plots, twr.studies ---------------------------------------------------------
    M + "settling_time": lambda: a([0.0, 1.0], [1.0, 0.0]),
    PL + "plot_gains": lambda: a(response()),
    PL + "plot_paths": lambda: a(response()),
    PL + "plot_postures": lambda: a(response()),
    M + "heading_error": lambda: a(response()),
    M + "position_error": lambda: a(response()),
    M + "signal": lambda: a(response(), "x_e"),
    M + "tracking_summary": lambda: a(response()),
    S + "compare": lambda: a(),
    S + "comparison_table": lambda: a({}),
    S + "markdown_table": lambda: a(None),
    S + "plot_error_overlay": lambda: a({}),
    S + "plot_path_overlay": lambda: a({}),
    S + "run_comparison": lambda: a(),
    "mrac_control.twr.metrics.tracking.metrics_from_arrays":
        lambda: a(*([np.zeros(2)] * 8)),
    M + "tracking_metrics": lambda: a(response()),
    P + "connection_table": lambda: a(response()),
    P + "draw_block_diagram": lambda: a(None),
    PL + "plot_robot_paths": lambda: a(response()),
    PL + "plot_wheel_speeds": lambda: a(response()),
    M + "tracking_error_stats": lambda: a(response()),
    M + "true_position_error": lambda: a(response()),
    "mrac_control.twr.studies.sample_time.SampleTimeStudy":
        lambda: a(None, {}, "diverged", "paper"),
    S + "plot_sample_time_study": lambda: a(None),
    S + "sample_time_study": lambda: a(),
    S + "plot_uncertainty_study": lambda: a(None),
    S + "uncertainty_grid": lambda: a(),
    S + "dynamic_grid": lambda: a(),
    S + "uncertainty_study": lambda: a(),
    S + "uncertainty_table": lambda: a(None),
    # --- twr.batch, twr.sweeps -------------------------------------------------------------
    B + "simulate_batch": lambda: a([scenario()]),
    B + "BatchResponse": lambda: a(np.zeros(2), [], [], []),
    B + "fused_loop": lambda: a(scenario()),
    B + "simulate_fused": lambda: a(scenario()),
    SW + "monte_carlo": lambda: a(2),
    SW + "sweep": lambda: a({"dx_a": [0.0]}),
    SW + "scenario_variant": lambda: a(scenario()),
    # --- examples ---------------------------------------------------------
    E + "rohrs_gains": lambda: a(response()),
    "mrac_control.examples.rohrs.rohrs_input": lambda: a(),
    E + "rohrs_law": lambda: a(),
    E + "rohrs_loop": lambda: a(),
    "mrac_control.examples.rohrs.rohrs_plant": lambda: a(),
    "mrac_control.examples.rohrs.rohrs_reference": lambda: a(0.0),
    "mrac_control.examples.rohrs.rohrs_reference_model": lambda: a(),
    E + "rohrs_summary": lambda: a(response()),
    E + "simulate_rohrs": lambda: a(),
    E + "stability_interval": lambda: a(),
    "mrac_control.examples._common.BenchmarkSummary":
        lambda: a("x", 0.0, (0.0, 1.0)),
    E + "wing_rock": lambda: a(),
    E + "wing_rock_loop": lambda: a(),
    E + "wing_rock_steps": lambda: a(),
    E + "satellite_spin": lambda: a(),
    E + "mass_spring_damper": lambda: a(),
    E + "l1_benchmark": lambda: a(),
    E + "astrom_mit": lambda: a(),
    E + "astrom_lyapunov": lambda: a(),
    # --- twr.physics (no engine is loaded: the keyword fails first) -------
    PH + "Robot": lambda: a("x.urdf"),
    PH + "Robot.replace": lambda: a(physics.Robot("x.urdf")),
    PH + "husky": lambda: a(),
    PH + "caster_robot": lambda: a(),
    PH + "DriveGeometry": lambda: a(0.1, 0.4, 0.0, ("l",), ("r",),
                                    (1.0, 1.0), 1.0, 5.0, 2.0),
    PH + "robot_geometry": lambda: a(),
    PH + "simulate_physics": lambda: a("kanayama", twr.circle()),
    PH + "PhysicsOptions": lambda: a(),
    PH + "HeldCommand": lambda: a(0.1, 0.0),
    PH + "engine_available": lambda: a("bullet"),
    # --- cli --------------------------------------------------------------
    C + "main": lambda: a(["--help"]),
    C + "build_parser": lambda: a(),
    # --- kernel -----------------------------------------------------------
    K + "Kernel": lambda: a(None, _output_nothing, _pack_nothing),
    K + "kernel_system": lambda: a(
        mc.kernel.Kernel(None, _output_nothing, _pack_nothing),
        inputs=["u"], outputs=["y"]),
    K + "kernel_of": lambda: a(law()),
    K + "with_param_prefix": lambda: a(law(), "inner_"),
    K + "Layout": lambda: a("gain", mc.kernel.layout.real("k")),
    K + "Layout.pack": lambda: a(mc.kernel.Layout(
        "keywords", mc.kernel.layout.real("k")), k=1.0),
}


def _pack_nothing(params, horizon):
    return np.zeros(0)


def _output_nothing(t, x, u, theta, y):
    y[0] = 0.0

#: Callables whose unknown-keyword error is not ours to word.
NOT_NAMED = {
    # Warning.__init__ (a builtin) says "takes no keyword arguments".
    P + "MatchingWarning": "a warning category, built by warnings.warn",
}

#: Factories in files another branch is editing (issue 10), and
#: `mrac_control.kernel.kernel_system`, public since ``kernel`` became a
#: package (it passes ``**kwargs`` to `control.nlsys` unchecked): they
#: reject the keyword (python-control's nlsys does), but the message does
#: not start with it yet. strict: passing again means the row can go.
PENDING = set()


def test_every_public_callable_has_a_row():
    public = set(public_callables())
    assert sorted(public - set(ARGS) - set(NOT_NAMED)) == []
    assert sorted(set(ARGS) - public) == []         # no stale rows


def _rows():
    rows = []
    for name in sorted(ARGS):
        marks = [pytest.mark.xfail(strict=True, reason="issue 10 branch")
                 ] if name in PENDING else []
        rows.append(pytest.param(name, marks=marks, id=name[len(P):]))
    return rows


@pytest.mark.parametrize("name", _rows())
def test_unknown_keyword_is_a_type_error(name):
    func = public_callables()[name]
    args, kwargs = ARGS[name]()
    with pytest.raises(TypeError) as info:
        func(*args, **kwargs, **{KEY: 1})
    # Our own check (the message starts with the keyword) or Python's
    # (an explicit signature, also behind ``dataclasses.replace``): not a
    # later failure of the arguments, nor python-control's wording.
    message = str(info.value)
    assert (message.startswith(f"{KEY}:")
            or f"unexpected keyword argument '{KEY}'" in message), message


def test_not_named_ones_still_refuse():
    for name in NOT_NAMED:
        with pytest.raises(TypeError):
            public_callables()[name](**{KEY: 1})


def test_close_match_is_suggested():
    with pytest.raises(TypeError, match=r"^gama: unknown keyword of "
                                        r"adaptive_law; did you mean gamma"):
        mc.adaptive_law(EYE2, EYE2, gama=1.0)
    with pytest.raises(TypeError, match=r"^inplst: unknown keyword of "
                                        r"tracking_loop; did you mean "
                                        r"inplist"):
        twr.tracking_loop(twr.kanayama_law(), inplst=["u_b"])


def test_params_keyword_sets_the_block_defaults():
    """The standard ``params`` keyword reaches the block (was a clash)."""
    law_block = twr.kanayama_law(Kx=2.0, params={"Ky": 5.0})
    assert law_block.params == {"Kx": 2.0, "Ky": 5.0, "Ktheta": 16.0}
    # Kanayama's u_2 = -u_b (Ky y_e + Ktheta sin psi_e) = -5 * 0.1 at
    # (x_e, y_e, psi_e, u_b) = (0, 0.1, 0, 1), and u_1 = 0.
    out = law_block.output(0.0, [], [0.0, 0.1, 0.0, 1.0])
    np.testing.assert_allclose(out, [0.0, -0.5])


def test_dt_refused_on_continuous_blocks():
    """A block with continuous states refuses dt (it would reinterpret
    its equations); a static block takes it as python-control does."""
    for factory in (lambda **k: twr.lqi_law(2.0, 0.5, **k),
                    lambda **k: twr.kanayama_i_law(**k),
                    lambda **k: mc.mit_rule_law(1.0, **k),
                    lambda **k: mc.indirect_adaptive_law(
                        -EYE2, EYE2, A_0=-EYE2, B_0=EYE2, **k)):
        with pytest.raises(ValueError, match="^dt: "):
            factory(dt=0.1)
    assert twr.lqr_law(2.0, 0.5, dt=0.1).dt == 0.1
