"""Robots on Bullet: detection from real URDF files, open-loop driving, a
robot written inside a test, the tracked point, payload and friction.

The expected numbers come from the model files: the Husky of
``pybullet_data`` (wheel cylinders of radius 0.17775 m at x = +-0.256 m,
y = +-0.2854 m; chassis 33.455 kg, four wheels 2.637 kg, six links
without ``<inertial>``, 1 kg each in Bullet), the shipped caster robot
(``physics/models/caster_robot.urdf``: R 0.1 m, track 0.4 m, wheel
limits 10 rad/s and 2 N m, 6.0 kg of which the chassis 4.5 kg) and the
robot written below. Runs are open loop (`HeldCommand`), 2-3 s.
"""

import numpy as np
import pytest

pytest.importorskip("pybullet")

from mrac_control import twr  # noqa: E402
from mrac_control.twr.physics import (HeldCommand, PhysicsOptions,  # noqa
                                      Robot, caster_robot, husky,
                                      robot_geometry, simulate_physics)
from mrac_control.twr.physics.bullet_world import BulletWorld  # noqa: E402

LINE = twr.straight_line(speed=0.5, duration=3.0)


def held(robot, u, r, horizon=3.0, **options):
    return simulate_physics(HeldCommand(u, r), LINE, horizon, robot=robot,
                            options=PhysicsOptions(**options))


# --- detection through real URDF files -------------------------------------

def test_husky_detected_from_its_urdf():
    g = robot_geometry(husky())
    assert g.left == ("front_left_wheel", "rear_left_wheel")
    assert g.right == ("front_right_wheel", "rear_right_wheel")
    assert g.signs == (1.0,) * 4
    assert g.wheel_radius == pytest.approx(0.17775, abs=1e-6)
    assert g.track_width == pytest.approx(2 * 0.2854, abs=1e-6)
    assert g.wheelbase == pytest.approx(2 * 0.256, abs=1e-6)
    # the URDF gives no limits: the description's (Clearpath's)
    assert (g.max_speed, g.max_turn_rate, g.motor_torque) == (1.0, 2.0, 50.0)
    assert g.total_mass == pytest.approx(33.455 + 4 * 2.637 + 6.0)
    # the base: footprint (1 kg), chassis, imu, plate, rail, two bumpers
    assert g.base_mass == pytest.approx(33.455 + 6.0)


def test_caster_robot_detected_with_its_own_limits():
    with BulletWorld(caster_robot(), ground=False) as world:
        g = world.geometry
        joints = {j.name: j for j in world.joints}
    assert g.left == ("left_wheel_joint",) and g.right == ("right_wheel_joint",)
    assert g.wheel_radius == pytest.approx(0.1)
    assert g.track_width == pytest.approx(0.4)
    assert g.wheelbase == 0.0
    assert g.max_speed == pytest.approx(0.1 * 10.0)           # R w_max
    assert g.max_turn_rate == pytest.approx(2 * 0.1 * 10.0 / 0.4)
    assert g.motor_torque == 2.0
    assert g.total_mass == pytest.approx(6.0)
    assert g.base_mass == pytest.approx(4.5)
    swivel, caster = joints["caster_swivel_joint"], joints["caster_wheel_joint"]
    assert swivel.parent_is_base and swivel.radius is None
    np.testing.assert_allclose(swivel.axis, [0, 0, 1], atol=1e-9)
    np.testing.assert_allclose(swivel.position, [-0.22, 0, 0], atol=1e-6)
    assert not caster.parent_is_base and caster.radius == pytest.approx(0.04)
    np.testing.assert_allclose(caster.position, [-0.25, 0, -0.06], atol=1e-6)


def test_r2d2_is_refused_its_wheels_spin_about_x():
    """pybullet_data's r2d2 has four wheel hinges, but they spin about
    its base's x axis (its legs stand at x = +-0.22 m: it rolls along y),
    so no wheel spins about y; named, they are refused for their axis."""
    with pytest.raises(ValueError, match=r"no driven wheels found.*"
                       r"'right_front_wheel_joint' \(hinge, axis \(1, 0,"):
        robot_geometry(Robot("r2d2.urdf", max_speed=1.0, motor_torque=10.0))
    named = Robot("r2d2.urdf", left_wheels=["left_front_wheel_joint"],
                  right_wheels=["right_front_wheel_joint"])
    with pytest.raises(ValueError, match=r"left_wheels: joint "
                       r"'left_front_wheel_joint' spins about \(1, 0"):
        robot_geometry(named)
    with pytest.raises(ValueError, match="left_wheels: joint 'head_swivel' "
                       "spins about"):
        robot_geometry(Robot("r2d2.urdf", left_wheels=["head_swivel"],
                             right_wheels=["right_front_wheel_joint"]))
    with pytest.raises(ValueError, match="left_wheels: joint "
                       "'gripper_extension' is a slide joint, not a hinge"):
        robot_geometry(Robot("r2d2.urdf", left_wheels=["gripper_extension"],
                             right_wheels=["head_swivel"]))


def test_missing_file_and_other_formats(tmp_path):
    with pytest.raises(ValueError, match="model: no file 'no/such.urdf'"):
        robot_geometry(Robot("no/such.urdf"))
    mjcf = tmp_path / "robot.xml"
    mjcf.write_text("<mujoco/>")
    with pytest.raises(ValueError, match="model: the Bullet engine loads "
                       "URDF files"):
        robot_geometry(Robot(mjcf))


def test_payload_is_added_to_the_base():
    g = robot_geometry(husky().replace(payload=40.0))
    assert g.total_mass == pytest.approx(50.003 + 40.0)
    assert g.base_mass == pytest.approx(39.455 + 40.0)


# --- open loop: what the geometry predicts ---------------------------------

@pytest.mark.parametrize("robot", [caster_robot(), husky()],
                         ids=["caster", "husky"])
def test_straight_at_constant_speed(robot):
    """u held: the wheels turn at u / R and the robot moves at R w.

    2 %: rolling without slip gives u = R w exactly; what is left is
    the contacts' small longitudinal slip and the first samples, when
    the servos bring the wheels up to speed. Sideways it stays within
    2 cm over 1.5 m (the contacts settling in the first samples turn
    the skid steer by a few mrad)."""
    run = held(robot, 0.5, 0.0)
    out, g = run.outputs, run.info["geometry"]
    late = run.time >= 1.0
    w = 0.5 * (out["w_R_true"][late] + out["w_L_true"][late])
    assert out["w_R"][0] == pytest.approx(0.5 / g.wheel_radius)
    assert np.mean(w) == pytest.approx(0.5 / g.wheel_radius, rel=0.01)
    assert np.mean(out["u_a_true"][late]) == pytest.approx(
        g.wheel_radius * np.mean(w), rel=0.02)
    assert out["x_a_true"][-1] - out["x_a_true"][0] == pytest.approx(
        0.5 * 3.0, rel=0.03)
    assert np.max(np.abs(out["y_a_true"])) < 0.02
    assert out["tilt"].max() < 0.05 and not run.info["flipped"]  # pitch as it starts


def test_caster_robot_turns_in_place_as_predicted():
    """r held, u = 0: r = R (w_R - w_L) / b, to 2 %.

    Two wheels on one axle turn the robot about the axle's midpoint (its
    base origin) without any sideways slip; the caster swivels and
    follows. The origin stays put (within 3 cm: the caster's swivel as
    it turns round at the start)."""
    run = held(caster_robot(), 0.0, 2.0)
    out, g = run.outputs, run.info["geometry"]
    late = run.time >= 1.0
    w_R, w_L = np.mean(out["w_R_true"][late]), np.mean(out["w_L_true"][late])
    assert w_R == pytest.approx(2.0 * 0.4 / 2 / 0.1, rel=0.01)
    assert w_L == pytest.approx(-w_R, rel=0.01)
    predicted = g.wheel_radius * (w_R - w_L) / g.track_width
    assert np.mean(out["r_a_true"][late]) == pytest.approx(predicted, rel=0.02)
    assert np.hypot(out["x_a_true"], out["y_a_true"]).max() < 0.03


def test_skid_steer_turns_slower_than_its_wheels_say():
    """The Husky's wheels turn as commanded but the robot turns at a
    fraction of R (w_R - w_L) / b: its four contacts, 0.256 m ahead of
    and behind the centre, must slide sideways to turn, and that sliding
    friction resists the turn. Bullet gives 0.3-0.6 of the prediction
    (less at the larger rate), so only bounds are stated."""
    run = held(husky(), 0.0, 1.0)
    out, g = run.outputs, run.info["geometry"]
    late = run.time >= 1.0
    w_R, w_L = np.mean(out["w_R_true"][late]), np.mean(out["w_L_true"][late])
    assert w_R == pytest.approx(1.0 * g.track_width / 2 / g.wheel_radius,
                                rel=0.01)
    predicted = g.wheel_radius * (w_R - w_L) / g.track_width
    efficiency = np.mean(out["r_a_true"][late]) / predicted
    assert 0.15 < efficiency < 0.8


# --- a robot written by the user -------------------------------------------

#: Two wheels (R 0.06 m, track 0.3 m; the right axis along -y) and a
#: frictionless ball skid behind; the chassis' centre of mass 10 cm behind
#: the axle, so Bullet's base (its COM frame) is not the base origin.
OWN_URDF = """<robot name="own">
 <link name="base"><inertial><origin xyz="-0.1 0 0.02"/><mass value="2.0"/>
  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
  </inertial><collision><origin xyz="-0.1 0 0.02"/><geometry>
  <box size="0.25 0.2 0.04"/></geometry></collision></link>
 <link name="l"><inertial><mass value="0.5"/><inertia ixx="0.0005" ixy="0"
  ixz="0" iyy="0.0009" iyz="0" izz="0.0005"/></inertial><collision>
  <origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.06" length="0.03"/>
  </geometry></collision></link>
 <link name="r"><inertial><mass value="0.5"/><inertia ixx="0.0005" ixy="0"
  ixz="0" iyy="0.0009" iyz="0" izz="0.0005"/></inertial><collision>
  <origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.06" length="0.03"/>
  </geometry></collision></link>
 <link name="skid"><contact><lateral_friction value="0"/></contact>
  <inertial><mass value="0.2"/><inertia ixx="0.0001" ixy="0" ixz="0"
  iyy="0.0001" iyz="0" izz="0.0001"/></inertial><collision><geometry>
  <sphere radius="0.03"/></geometry></collision></link>
 <joint name="wl" type="continuous"><parent link="base"/><child link="l"/>
  <origin xyz="0 0.15 0"/><axis xyz="0 1 0"/>
  <limit effort="1.0" velocity="12.0"/></joint>
 <joint name="wr" type="continuous"><parent link="base"/><child link="r"/>
  <origin xyz="0 -0.15 0"/><axis xyz="0 -1 0"/>
  <limit effort="1.0" velocity="12.0"/></joint>
 <joint name="s" type="fixed"><parent link="base"/><child link="skid"/>
  <origin xyz="-0.2 0 -0.03"/></joint>
</robot>
"""
#: The whole robot's centre of mass, by hand: the wheels sit on the axle
#: (x = 0), so x = (2.0 (-0.1) + 0.2 (-0.2)) / (2.0 + 2 * 0.5 + 0.2).
OWN_COM_X = (2.0 * -0.1 + 0.2 * -0.2) / 3.2


@pytest.fixture
def own(tmp_path):
    path = tmp_path / "own.urdf"
    path.write_text(OWN_URDF)
    return Robot(path)


def test_a_robot_written_in_the_test(own):
    g = robot_geometry(own)
    assert (g.left, g.right, g.signs) == (("wl",), ("wr",), (1.0, -1.0))
    assert g.wheel_radius == pytest.approx(0.06)
    assert g.track_width == pytest.approx(0.3)
    assert g.max_speed == pytest.approx(0.06 * 12.0)
    assert g.total_mass == pytest.approx(3.2)
    assert g.base_mass == pytest.approx(2.2)         # base + welded skid
    run = held(own, 0.4, 0.0, horizon=2.0)
    late = run.time >= 1.0
    assert np.mean(run.outputs["u_a_true"][late]) == pytest.approx(0.4,
                                                                   rel=0.02)
    assert np.mean(run.outputs["w_R_true"][late]) == pytest.approx(
        0.4 / 0.06, rel=0.01)                    # sign-corrected
    assert abs(run.outputs["y_a_true"][-1]) < 0.01


def test_tracked_point_origin_against_com(own):
    """The 'com' point is the origin plus the hand-derived COM offset.

    The 'com' robot is started with its tracked point at (OWN_COM_X, 0),
    which puts its base origin at (0, 0), where the 'origin' robot
    starts: the same robot in the same place, so both runs move alike,
    and at every sample the centre of mass sits OWN_COM_X = -7.5 cm
    along the base's heading from the origin. Turning in place, the
    origin (the axle's midpoint) stays within 2 cm of its start while
    the centre of mass circles it; Bullet's own base position (its COM
    frame, 10 cm behind the axle) is neither point."""
    origin = held(own, 0.0, 2.0, horizon=2.0)
    com = simulate_physics(HeldCommand(0.0, 2.0), LINE, 2.0,
                           robot=own.replace(tracked_point="com"),
                           offset=(OWN_COM_X, 0.0, 0.0))
    x, y, psi = (origin.outputs[k] for k in ("x_a_true", "y_a_true",
                                             "psi_a_true"))
    assert psi[-1] > 3.0                                     # it turned
    assert np.hypot(x, y).max() < 0.02
    assert np.hypot(x[0], y[0]) < 0.002             # placed at the start
    np.testing.assert_allclose(com.outputs["x_a_true"],
                               x + OWN_COM_X * np.cos(psi), atol=1e-4)
    np.testing.assert_allclose(com.outputs["y_a_true"],
                               y + OWN_COM_X * np.sin(psi), atol=1e-4)
    # the yaw rate is the base's; the forward velocity of the centre of
    # mass is that of the origin (the offset lies along x)
    np.testing.assert_allclose(com.outputs["r_a_true"],
                               origin.outputs["r_a_true"], atol=1e-4)
    np.testing.assert_allclose(com.outputs["u_a_true"],
                               origin.outputs["u_a_true"], atol=1e-4)


# --- friction ---------------------------------------------------------------

def test_friction_change_mid_run_makes_the_wheels_slip():
    """0.5 m/s held; at t = 0 the wheels' friction drops to 0.01: they
    spin at 0.5 / R but the robot gains at most mu g per second, under
    0.1 m/s in 1 s; without the change it is at 0.5 m/s."""
    slippery = held(caster_robot(), 0.5, 0.0, horizon=1.0,
                    friction_change=(0.0, 0.01))
    assert slippery.outputs["u_a_true"][-1] < 0.1
    assert slippery.outputs["w_R_true"][-1] == pytest.approx(5.0, rel=0.05)
    grip = held(caster_robot(), 0.5, 0.0, horizon=1.0,
                friction_change=(0.9, 0.01))
    assert grip.outputs["u_a_true"][-1] > 0.45
