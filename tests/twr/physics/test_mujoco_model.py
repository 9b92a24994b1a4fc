"""The limits `mujoco_model` reads from a compiled MuJoCo model."""

import pytest

mujoco = pytest.importorskip("mujoco")

from mrac_control.twr.physics.mujoco_model import _actuator_limits  # noqa: E402

MODEL = """<mujoco>
  <worldbody>
    <body name="wheel">
      <joint name="hinge" type="hinge" axis="0 1 0" {joint}/>
      <geom type="cylinder" size="0.1 0.02" mass="0.4"/>
    </body>
  </worldbody>
  <actuator>
    <velocity joint="hinge" kv="1" ctrlrange="-8 8" {actuator}/>
  </actuator>
</mujoco>
"""


def limits(joint="", actuator=""):
    model = mujoco.MjModel.from_xml_string(
        MODEL.format(joint=joint, actuator=actuator))
    return _actuator_limits(model, mujoco.mj_name2id(
        model, mujoco.mjtObj.mjOBJ_JOINT, "hinge"))


@pytest.mark.parametrize("joint, actuator, effort", [
    ("", "", None),                                    # no force limit
    ("", 'forcerange="-1.5 1.5"', 1.5),                # the servo's
    ('actuatorfrcrange="-1 1"', "", 1.0),              # the joint's
    # both: the joint clamps the servo's force, so the tighter one holds
    ('actuatorfrcrange="-1 1"', 'forcerange="-1.5 1.5"', 1.0),
    ('actuatorfrcrange="-2.5 2.5"', 'forcerange="-1.5 1.5"', 1.5),
])
def test_the_effort_limit_is_the_tightest_on_the_joint(joint, actuator, effort):
    velocity, got = limits(joint, actuator)
    assert velocity == 8.0              # the velocity servo's control range
    assert got == effort
