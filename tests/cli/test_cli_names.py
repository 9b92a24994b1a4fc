"""The CLI's static names are the registries' names.

The parsers offer copies (`mrac_control.cli.names`) so that ``--help``
and argument errors do not import python-control; a name registered or
renamed in a registry fails here until the copy says so.
"""

from mrac_control.cli import names
from mrac_control.twr.control.registry import CONTROLLERS
from mrac_control.twr.scenarios import SCENARIOS
from mrac_control.twr.studies import comparison, husky_study
from mrac_control.twr.studies.uncertainty import dynamic_grid, uncertainty_grid


def test_the_scenario_and_controller_names_are_the_registries():
    assert names.SCENARIOS == tuple(sorted(SCENARIOS))
    assert names.CONTROLLERS == tuple(sorted(CONTROLLERS))
    assert names.DEFAULT_SCENARIOS == tuple(comparison.DEFAULT_SCENARIOS)
    assert names.DEFAULT_CONTROLLERS == tuple(comparison.DEFAULT_CONTROLLERS)


def test_the_study_names_are_the_studies():
    assert names.UNCERTAINTY_CASES == tuple(uncertainty_grid())
    assert names.DYNAMIC_CASES == tuple(dynamic_grid())
    assert names.HUSKY_CONTROLLERS == tuple(husky_study.HUSKY_CONTROLLERS)
    assert names.HUSKY_TRAJECTORIES == tuple(husky_study.HUSKY_TRAJECTORIES)
    assert names.HUSKY_INNER_LOOPS == tuple(husky_study.HUSKY_INNER_LOOPS)


def test_the_physics_names_are_the_physics_study():
    from mrac_control.twr.studies import physics_study

    assert names.STUDY_ROBOTS == tuple(physics_study.STUDY_ROBOTS)
    assert names.STUDY_CASES == tuple(physics_study.STUDY_CASES)
    assert names.PHYSICS_ENGINES == ("bullet", "mujoco")
