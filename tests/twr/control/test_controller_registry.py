"""The registry of controllers: each controller module registers itself.

`twr.register` adds a factory under a name, `twr.CONTROLLERS` is the
read-only view and `twr.controller_blocks(name, scenario, **options)`
builds one; a controller registered from outside the package runs on
every path that takes a name.
"""

import pathlib
import re

import control as ct
import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.control import registry

DOCS = pathlib.Path(__file__).resolve().parents[3] / "docs"
PACKAGE = ["mrac", "mrac_saturation", "lqr", "place", "kanayama", "lqi",
           "kanayama_i", "mrac_bias", "mrac_feedforward", "mrac_matched",
           "mrac_matched_bias", "mrac_integral"]


@pytest.fixture
def restore_registry():
    saved = dict(registry._FACTORIES)
    yield
    registry._FACTORIES.clear()
    registry._FACTORIES.update(saved)


def _zero_law(name="zero"):
    """u = 0: robot A drives with robot B's commands."""
    return ct.ss([], [], [], np.zeros((2, 3)), inputs=["x_e", "y_e", "psi_e"],
                 outputs=["u[0]", "u[1]"], name=name)


def test_the_package_registers_its_twelve_controllers():
    assert sorted(twr.CONTROLLERS) == sorted(PACKAGE)


def test_the_registry_is_read_only():
    with pytest.raises(TypeError):
        twr.CONTROLLERS["mine"] = lambda scenario: None


@pytest.mark.parametrize("name", PACKAGE)
def test_every_controller_builds_a_law_with_the_loop_outputs(name):
    scenario = twr.paper_scenario()
    if name == "mrac_saturation":
        scenario = scenario.replace(robot=twr.RobotOptions(
            max_wheel_speed=30.0))
    blocks = twr.controller_blocks(name, scenario)
    assert list(blocks.blocks[0].output_labels)[:2] == ["u[0]", "u[1]"]
    assert set(blocks.initial_state) <= {b.name for b in blocks.blocks}


@pytest.mark.parametrize("name", PACKAGE)
def test_every_controller_refuses_an_unknown_option(name):
    with pytest.raises(TypeError, match="not_a_keyword"):
        twr.controller_blocks(name, twr.paper_scenario(), not_a_keyword=1)


def test_options_reach_the_factory():
    # place with poles -1, -2, -3: A - B K has exactly these eigenvalues
    scenario = twr.paper_scenario()
    law = twr.controller_blocks("place", scenario,
                                poles=[-1.0, -2.0, -3.0]).blocks[0]
    K = -np.column_stack([law.output(0.0, [], np.eye(3)[i])
                          for i in range(3)])
    plant = twr.linearized_plant(*scenario.operating_point())
    poles = np.linalg.eigvals(np.asarray(plant.A) - np.asarray(plant.B) @ K)
    np.testing.assert_allclose(np.sort(poles.real), [-3.0, -2.0, -1.0],
                               atol=1e-9)
    assert law.name == "place"
    assert twr.controller_blocks("lqr", scenario,
                                 name="mine").blocks[0].name == "mine"


def test_options_with_a_block_are_refused():
    with pytest.raises(TypeError, match="^poles: options are for a "
                                        "controller given by name"):
        twr.controller_blocks(_zero_law(), twr.paper_scenario(), poles=[-1])


def test_an_unknown_name_lists_the_registered_ones():
    with pytest.raises(ValueError, match=r"^controller: unknown name 'pd'.*"
                                         r"'kanayama'"):
        twr.controller_blocks("pd", twr.paper_scenario())


def test_a_registered_controller_runs_on_the_loop(restore_registry):
    @twr.register("zero")
    def zero_controller(scenario, name="zero"):
        return twr.ControllerBlocks((_zero_law(name),), {})

    assert twr.CONTROLLERS["zero"] is zero_controller
    response = twr.simulate(twr.paper_scenario(), horizon=2.0, controller="zero",
                            rtol=1e-10, atol=1e-12)
    # with u = 0, A is a unicycle driven by u_b = 2, r_b = 0.5 from
    # (0.2, 3, pi/2): psi = psi0 + r t, x = x0 + (u/r)(sin psi - sin psi0)
    t = response.time[-1]
    x0, y0, psi0 = 0.2, 3.0, np.pi / 2
    psi = psi0 + 0.5 * t
    expected = [x0 + 4.0 * (np.sin(psi) - np.sin(psi0)),
                y0 - 4.0 * (np.cos(psi) - np.cos(psi0))]
    got = [response.outputs["x_a"][-1], response.outputs["y_a"][-1]]
    np.testing.assert_allclose(got, expected, atol=1e-7)


def test_register_called_with_the_factory(restore_registry):
    def zero_controller(scenario):
        return twr.ControllerBlocks((_zero_law(),), {})

    assert twr.register("zero", zero_controller) is zero_controller
    assert twr.register("zero", zero_controller) is zero_controller  # again
    assert "zero" in twr.CONTROLLERS


def test_a_taken_name_is_refused_unless_replaced(restore_registry):
    def other(scenario):
        return twr.ControllerBlocks((_zero_law("lqr"),), {})

    with pytest.raises(ValueError, match="^name: 'lqr' is already "
                                         "registered"):
        twr.register("lqr", other)
    twr.register("lqr", other, replace=True)
    assert twr.CONTROLLERS["lqr"] is other


@pytest.mark.parametrize("name, factory, error, match", [
    (3, len, TypeError, "^name: expected a str"),
    ("", len, ValueError, "^name: must not be empty"),
    ("x", 3, TypeError, "^factory: expected a callable"),
])
def test_bad_registrations(name, factory, error, match):
    with pytest.raises(error, match=match):
        twr.register(name, factory)


def test_the_controllers_page_lists_every_registered_name():
    page = (DOCS / "guide" / "controllers.md").read_text()
    table = page.split("## The registered controllers")[1].split("##")[0]
    listed = re.findall(r"^\| `(\w+)` \|", table, re.M)
    assert listed == list(twr.CONTROLLERS)
