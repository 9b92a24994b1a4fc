"""The public packages of mrac_control, for the tests that walk them."""

import importlib
import pkgutil

import mrac_control

#: Public modules that are not packages but have their own API page (the
#: Bullet ones: they need the ``bullet`` extra, so no package imports them).
PUBLIC_MODULES = ("mrac_control.twr.bullet",
                  "mrac_control.twr.studies.husky",
                  "mrac_control.twr.studies.husky_study",
                  "mrac_control.twr.studies.physics_study")

#: Names that left the packages' ``__all__`` (issue 30: the public surface
#: cut to the names a user task needs), each still importable from the
#: module that defines it: former package name -> defining module. The
#: contract tests (keywords, docstrings) keep checking them there.
MOVED = {
    "mrac_control.gain_labels": "mrac_control.blocks.gain_packing",
    "mrac_control.pack_gains": "mrac_control.blocks.gain_packing",
    "mrac_control.unpack_gains": "mrac_control.blocks.gain_packing",
    "mrac_control.IdealGains": "mrac_control.design.matching",
    "mrac_control.MatchedModel": "mrac_control.design.matching",
    "mrac_control.ReferenceModelReport": "mrac_control.design.report",
    "mrac_control.check_matching": "mrac_control.design.matching",
    "mrac_control.DISCRETIZATIONS": "mrac_control.blocks.discrete",
    "mrac_control.SampledSystem": "mrac_control.sim.sampled",
    "mrac_control.Features": "mrac_control.blocks.features",
    "mrac_control.SHLFeatures": "mrac_control.blocks.shl",
    "mrac_control.ConcurrentLearning": "mrac_control.blocks.concurrent",
    "mrac_control.HistoryStack": "mrac_control.blocks.concurrent",
    "mrac_control.twr.body_frame_error": "mrac_control.twr.models.posture",
    "mrac_control.twr.wrap_angle": "mrac_control.twr.models.posture",
    "mrac_control.twr.body_velocities": "mrac_control.twr.models.wheels",
    "mrac_control.twr.saturate_wheel_speeds": "mrac_control.twr.models.wheels",
    "mrac_control.twr.wheel_speeds": "mrac_control.twr.models.wheels",
    "mrac_control.twr.velocity_pi": "mrac_control.twr.models.dynamic",
    "mrac_control.twr.velocity_mrac": "mrac_control.twr.models.velocity_mrac",
    "mrac_control.twr.limited_command": "mrac_control.twr.models.limits",
    "mrac_control.twr.saturation_deficit": "mrac_control.twr.control.antiwindup",
    "mrac_control.twr.line_scenario": "mrac_control.twr.scenarios",
    "mrac_control.twr.circle_far_scenario": "mrac_control.twr.scenarios",
    "mrac_control.twr.circle_reversed_scenario": "mrac_control.twr.scenarios",
    "mrac_control.twr.Feasibility": "mrac_control.twr.feasibility",
    "mrac_control.twr.Violation": "mrac_control.twr.feasibility",
    "mrac_control.twr.simulate_sampled": "mrac_control.twr.sampled",
    "mrac_control.twr.digital_controller": "mrac_control.twr.sampled",
    "mrac_control.twr.SampledLoop": "mrac_control.twr.sampled",
    "mrac_control.twr.velocity_pi_loop": "mrac_control.twr.control.inner_loop",
    "mrac_control.twr.velocity_adaptive_loop": "mrac_control.twr.control.inner_adaptive",
    "mrac_control.examples.rohrs_input": "mrac_control.examples.rohrs",
    "mrac_control.examples.rohrs_plant": "mrac_control.examples.rohrs",
    "mrac_control.examples.rohrs_reference": "mrac_control.examples.rohrs",
    "mrac_control.examples.rohrs_reference_model": "mrac_control.examples.rohrs",
    "mrac_control.examples.BenchmarkSummary": "mrac_control.examples._common",
    "mrac_control.twr.studies.SampleTimeStudy": "mrac_control.twr.studies.sample_time",
    "mrac_control.twr.metrics.metrics_from_arrays": "mrac_control.twr.metrics.tracking",
}


def public_packages():
    """`mrac_control` and its subpackages whose names have no underscore."""
    names = ["mrac_control"] + [
        info.name for info in pkgutil.walk_packages(mrac_control.__path__,
                                                    "mrac_control.")
        if info.ispkg and not any(part.startswith("_")
                                  for part in info.name.split("."))]
    return [importlib.import_module(name) for name in names]


def moved_objects():
    """Defining-module name -> object of each name of `MOVED`."""
    found = {}
    for old, module in MOVED.items():
        name = old.rsplit(".", 1)[1]
        found[f"{module}.{name}"] = getattr(importlib.import_module(module), name)
    return found
