"""Wheel detection and its refusals, on hand-made joint lists."""

import math

import numpy as np
import pytest

from mrac_control.twr.physics import DriveGeometry, Robot, caster_robot, husky
from mrac_control.twr.physics.detect import JointInfo, find_drive

Y, Z, X = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), \
    np.array([1.0, 0.0, 0.0])


def wheel(name, x, y, axis=Y, radius=0.1, base=True, kind="hinge",
          velocity=10.0, effort=2.0):
    return JointInfo(name, kind, base, np.asarray(axis, float),
                     np.array([x, y, 0.0]), radius, velocity, effort)


def two_wheels_and_caster():
    return [wheel("left", 0.0, 0.2), wheel("right", 0.0, -0.2, axis=-Y),
            wheel("swivel", -0.25, 0.0, axis=Z, radius=None),
            wheel("caster_wheel", -0.28, 0.0, base=False, radius=0.04)]


def test_two_wheels_and_a_caster():
    g = find_drive(two_wheels_and_caster(), Robot("x.urdf"))
    assert isinstance(g, DriveGeometry)
    assert g.left == ("left",) and g.right == ("right",)
    assert g.signs == (1.0, -1.0)     # the right axis points along -y
    assert g.wheel_radius == 0.1 and g.track_width == pytest.approx(0.4)
    assert g.wheelbase == 0.0
    # R w_max = 0.1 * 10; in place at the wheel limit: 2 R w_max / b
    assert g.max_speed == pytest.approx(1.0)
    assert g.max_turn_rate == pytest.approx(2 * 0.1 * 10 / 0.4)
    assert g.motor_torque == 2.0
    assert math.isnan(g.total_mass) and math.isnan(g.base_mass)
    assert g.wheels == ("left", "right")


def test_four_wheel_skid_steer_front_first():
    joints = [wheel("rl", -0.25, 0.28), wheel("fr", 0.25, -0.28),
              wheel("fl", 0.25, 0.30), wheel("rr", -0.25, -0.26)]
    g = find_drive(joints, Robot("x.urdf"))
    assert g.left == ("fl", "rl") and g.right == ("fr", "rr")
    assert g.track_width == pytest.approx(0.29 + 0.27)
    assert g.wheelbase == pytest.approx(0.5)
    assert g.signs == (1.0,) * 4


def test_six_wheels_with_the_robot_limits_winning():
    joints = [wheel(f"{s}{i}", x, y, velocity=None, effort=None)
              for i, x in enumerate((0.4, 0.0, -0.4))
              for s, y in (("l", 0.3), ("r", -0.3))]
    g = find_drive(joints, Robot("x.urdf", max_speed=1.5, motor_torque=20.0))
    assert g.left == ("l0", "l1", "l2") and g.right == ("r0", "r1", "r2")
    assert g.wheelbase == pytest.approx(0.8)
    # no model limit: the turn in place at max_speed, 2 v / b
    assert g.max_turn_rate == pytest.approx(2 * 1.5 / 0.6)
    assert g.motor_torque == 20.0


def test_named_wheels_override_detection_and_take_the_given_radius():
    joints = two_wheels_and_caster() + [
        wheel("odd_left", 0.1, 0.2, radius=None),
        wheel("odd_right", 0.1, -0.2, radius=None)]
    robot = Robot("x.urdf", left_wheels=["odd_left"],
                  right_wheels=("odd_right",), wheel_radius=0.12,
                  track_width=0.5, max_turn_rate=1.0)
    g = find_drive(joints, robot)
    assert g.left == ("odd_left",) and g.right == ("odd_right",)
    assert g.wheel_radius == 0.12 and g.track_width == 0.5
    assert g.max_speed == pytest.approx(0.12 * 10)
    assert g.max_turn_rate == 1.0


def test_no_wheels_lists_what_it_found():
    joints = [wheel("arm", 0.0, 0.0, axis=Z),
              wheel("lift", 0.0, 0.0, axis=Z, kind="slide")]
    with pytest.raises(ValueError, match=r"no driven wheels found.*expected "
                       r"hinge.*'arm' \(hinge, axis \(0, 0, 1\).*'lift' "
                       r"\(slide"):
        find_drive(joints, Robot("x.urdf"))


def test_wheels_off_the_base_are_not_driven():
    joints = [wheel("left", 0.0, 0.2, base=False),
              wheel("right", 0.0, -0.2, base=False)]
    with pytest.raises(ValueError, match="parent not the base"):
        find_drive(joints, Robot("x.urdf"))


def test_wheels_on_one_side_only():
    joints = [wheel("a", 0.2, 0.2), wheel("b", -0.2, 0.2)]
    with pytest.raises(ValueError, match=r"on the left only \(\['a', 'b'\].*"
                       r"expected at least one on each side"):
        find_drive(joints, Robot("x.urdf"))


def test_a_named_joint_that_is_not_a_hinge():
    joints = two_wheels_and_caster() + [wheel("rail", 0, 0.1, kind="slide")]
    robot = Robot("x.urdf", left_wheels=["rail"], right_wheels=["right"])
    with pytest.raises(ValueError, match="left_wheels: joint 'rail' is a "
                       "slide joint, not a hinge"):
        find_drive(joints, robot)


def test_a_named_hinge_not_about_y():
    robot = Robot("x.urdf", left_wheels=["left"], right_wheels=["swivel"])
    with pytest.raises(ValueError, match=r"right_wheels: joint 'swivel' "
                       r"spins about \(0, 0, 1\).*expected an axis along y"):
        find_drive(two_wheels_and_caster(), robot)


def test_an_unknown_name_lists_the_joints():
    robot = Robot("x.urdf", left_wheels=["left"], right_wheels=["rigth"])
    with pytest.raises(ValueError, match=r"right_wheels: no joint 'rigth'.*"
                       r"\['caster_wheel', 'left', 'right', 'swivel'\]"):
        find_drive(two_wheels_and_caster(), robot)


def test_sides_swapped_by_name_give_no_positive_track():
    robot = Robot("x.urdf", left_wheels=["right"], right_wheels=["left"])
    with pytest.raises(ValueError, match="track_width: .*expected a "
                       "positive track"):
        find_drive(two_wheels_and_caster(), robot)


@pytest.mark.parametrize("field, missing, message", [
    ("max_speed", dict(velocity=None), r"max_speed: the model gives no "
     r"velocity limit.*Robot\(max_speed=...\)"),
    ("max_speed", dict(velocity=0.0), "max_speed: the model gives no"),
    ("motor_torque", dict(effort=None), r"motor_torque: the model gives no "
     r"effort limit.*Robot\(motor_torque=...\)"),
])
def test_missing_limits(field, missing, message):
    joints = [wheel("l", 0, 0.2, **missing), wheel("r", 0, -0.2, **missing)]
    with pytest.raises(ValueError, match=message):
        find_drive(joints, Robot("x.urdf"))
    given = find_drive(joints, Robot("x.urdf", **{field: 3.0}))
    assert getattr(given, field) == 3.0


def test_missing_radius_of_named_wheels():
    joints = [wheel("l", 0, 0.2, radius=None), wheel("r", 0, -0.2)]
    robot = Robot("x.urdf", left_wheels=["l"], right_wheels=["r"])
    with pytest.raises(ValueError, match=r"wheel_radius: .*\['l'\].*"
                       r"Robot\(wheel_radius=...\)"):
        find_drive(joints, robot)


def test_robot_fields_are_checked():
    with pytest.raises(ValueError, match="tracked_point: expected one of"):
        Robot("x.urdf", tracked_point="centre")
    with pytest.raises(ValueError, match="payload: must be >= 0"):
        Robot("x.urdf", payload=-1.0)
    with pytest.raises(ValueError, match="max_speed: must be > 0"):
        Robot("x.urdf", max_speed=0.0)
    with pytest.raises(ValueError, match="left_wheels: give left_wheels "
                       "and right_wheels together"):
        Robot("x.urdf", left_wheels=["a"])
    with pytest.raises(TypeError, match="model: expected the path"):
        Robot(None)
    with pytest.raises(TypeError, match="robot: expected a Robot"):
        find_drive([], "husky")
    assert Robot("dir/my_bot.urdf").name == "my_bot"
    assert husky().replace(payload=40.0).payload == 40.0
    assert caster_robot().name == "caster_robot"
