"""MujocoWorld: the shipped robots and robots of a test's own on MuJoCo.

Expected numbers come from the model files themselves (read here with
ElementTree), from Bullet's stated rule for links without an inertial
(1 kg), and from the kinematics of a differential drive.
"""

import math
import pathlib
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

pytest.importorskip("mujoco")

from mrac_control.twr.physics.mujoco_world import MujocoWorld  # noqa: E402
from mrac_control.twr.physics.robot import (Robot, caster_robot,  # noqa: E402
                                            husky, model_path)


def _urdf(robot):
    return ElementTree.parse(model_path(robot)).getroot()


def _wheel_numbers(robot, names):
    """Radius, track and wheelbase of the named joints, from the URDF."""
    root = _urdf(robot)
    joints = {j.get("name"): j for j in root.findall("joint")}
    links = {lk.get("name"): lk for lk in root.iter("link")}
    xyz = [np.array(joints[n].find("origin").get("xyz").split(), float)
           for n in names]
    radii = [float(links[joints[n].find("child").get("link")]
                   .find("collision/geometry/cylinder").get("radius"))
             for n in names]
    left = [p[1] for p in xyz if p[1] > 0]
    right = [p[1] for p in xyz if p[1] < 0]
    x = [p[0] for p in xyz]
    return (np.mean(radii), np.mean(left) - np.mean(right), max(x) - min(x))


def _bullet_masses(robot):
    """Total and base mass by Bullet's rule: 1 kg without an inertial."""
    root = _urdf(robot)
    mass = {lk.get("name"): float(lk.find("inertial/mass").get("value"))
            if lk.find("inertial") is not None else 1.0
            for lk in root.iter("link")}
    children = {j.find("child").get("link"): j for j in root.findall("joint")}
    base = [name for name in mass if name not in children]    # the root
    grew = True
    while grew:     # links welded to the base by fixed joints
        grew = False
        for child, joint in children.items():
            if (child not in base and joint.get("type") == "fixed"
                    and joint.find("parent").get("link") in base):
                base.append(child)
                grew = True
    return sum(mass.values()), sum(mass[name] for name in base)


@pytest.mark.parametrize("robot, left, right", [
    (husky(), ("front_left_wheel", "rear_left_wheel"),
     ("front_right_wheel", "rear_right_wheel")),
    (caster_robot(), ("left_wheel_joint",), ("right_wheel_joint",))])
def test_wheels_and_masses_are_the_urdfs(robot, left, right):
    radius, track, wheelbase = _wheel_numbers(robot, left + right)
    total, base = _bullet_masses(robot)
    with MujocoWorld(robot) as world:
        g = world.geometry
        assert (g.left, g.right) == (left, right)
        assert g.signs == (1.0,) * len(left + right)
        assert g.wheel_radius == pytest.approx(radius, rel=1e-12)
        assert g.track_width == pytest.approx(track, rel=1e-12)
        assert g.wheelbase == pytest.approx(wheelbase, abs=1e-12)
        assert g.total_mass == pytest.approx(total, rel=1e-9)
        assert g.base_mass == pytest.approx(base, rel=1e-9)
        tilt = world.state()[5]
    assert tilt < 1e-3


def test_husky_numbers_and_caster_limits():
    with MujocoWorld(husky()) as world:
        g = world.geometry
    # Bullet: base_link 33.455 + 4 wheels of 2.637 + six 1 kg links
    assert g.total_mass == pytest.approx(33.455 + 4 * 2.637 + 6.0)
    assert g.base_mass == pytest.approx(33.455 + 6.0)
    with MujocoWorld(caster_robot()) as world:
        g = world.geometry
    # the URDF's limits: 10 rad/s on 0.1 m wheels, 0.4 m track, 2 N m
    assert (g.max_speed, g.max_turn_rate, g.motor_torque) == \
        pytest.approx((1.0, 5.0, 2.0))


def test_payload_adds_to_total_and_base():
    with MujocoWorld(husky().replace(payload=40.0)) as world:
        g = world.geometry
    total, base = _bullet_masses(husky())
    assert (g.total_mass, g.base_mass) == pytest.approx((total + 40,
                                                         base + 40))


def _drive(world, u, r, seconds):
    g = world.geometry
    b, R = g.track_width, g.wheel_radius
    world.drive((u + b * r / 2) / R, (u - b * r / 2) / R)
    world.step(round(seconds / world.time_step))
    return world.state()


@pytest.mark.parametrize("robot", [husky(), caster_robot()],
                         ids=["husky", "caster"])
def test_straight_at_the_rim_speed(robot):
    """Rolling without slip: u = R w, no turn."""
    with MujocoWorld(robot, posture=(1.0, -2.0, 0.7)) as world:
        u = 0.5 * world.geometry.max_speed
        _drive(world, u, 0.0, 1.0)
        start = world.state()
        end = _drive(world, u, 0.0, 1.0)
        R = world.geometry.wheel_radius
    assert end[6] == pytest.approx(u / R, rel=1e-3)
    assert end[3] == pytest.approx(R * end[6], rel=0.01)
    travelled = np.hypot(*(end[:2] - start[:2]))
    assert travelled == pytest.approx(u, rel=0.01)
    heading = math.atan2(end[1] - start[1], end[0] - start[0])
    assert heading == pytest.approx(0.7, abs=0.01)
    assert abs(end[2] - start[2]) < 0.01


def test_two_wheels_turn_in_place_as_the_geometry_says():
    """r = R (w_R - w_L) / b, the centre of the axle standing still."""
    with MujocoWorld(caster_robot()) as world:
        _drive(world, 0.0, 2.0, 1.0)
        end = _drive(world, 0.0, 2.0, 0.5)
    assert end[4] == pytest.approx(2.0, rel=0.03)
    assert np.hypot(end[0], end[1]) < 0.02


def test_a_skid_steer_turns_at_a_fraction_of_the_command():
    """The Husky's wheels must slide sideways to turn: it turns slower.

    Sliding Coulomb friction on four wheels at (+-0.256, +-0.2854) with
    the wheels at their commanded speed balances the yaw moments at
    r / r_cmd = 0.2854^2 / (0.2854^2 + 0.256^2) = 0.55; MuJoCo's soft
    contacts hop while sliding and turn it at about 0.3-0.45.
    """
    with MujocoWorld(husky()) as world:
        _drive(world, 0.0, 1.0, 1.0)
        yaw0 = world.state()[2]
        end = _drive(world, 0.0, 1.0, 1.0)
    rate = math.remainder(end[2] - yaw0, 2 * math.pi)
    assert 0.15 < rate < 0.6
    assert end[5] < 0.05
    assert np.hypot(end[0], end[1]) < 0.15


def test_yaw_is_wrapped_and_the_com_is_tracked():
    robot = caster_robot().replace(tracked_point="com")
    with MujocoWorld(robot, posture=(0.0, 0.0, 3.0)) as world:
        start = world.state()
        end = _drive(world, 0.0, 2.5, 0.5)
    # the whole robot's centre of mass from the URDF's inertials
    root = _urdf(robot)
    masses, xs = [], []
    offsets = {"base_link": 0.0, "left_wheel_link": 0.0,
               "right_wheel_link": 0.0, "caster_fork_link": -0.22,
               "caster_wheel_link": -0.25}
    for link in root.iter("link"):
        inertial = link.find("inertial")
        masses.append(float(inertial.find("mass").get("value")))
        xs.append(offsets[link.get("name")]
                  + float(inertial.find("origin").get("xyz").split()[0]))
    com_x = np.dot(masses, xs) / sum(masses)
    assert np.hypot(*start[:2]) == pytest.approx(abs(com_x), abs=2e-3)
    assert start[0] == pytest.approx(com_x * math.cos(3.0), abs=2e-3)
    assert -math.pi < end[2] < 0.0      # 3.0 + about 1.2 rad, wrapped
    # the centre of mass circles the axle: u = 0, r, at a radius |com_x|
    assert np.hypot(*end[:2]) == pytest.approx(abs(com_x), abs=5e-3)


def test_friction_changes_mid_run():
    """At mu = 0.02 the robot cannot accelerate faster than mu g."""
    with MujocoWorld(caster_robot()) as world:
        world.set_friction(0.02)
        end = _drive(world, 0.8, 0.0, 0.5)
        assert end[3] < 0.02 * 9.81 * 0.5 * 1.5 + 0.01
        world.set_friction(1.0)
        end = _drive(world, 0.8, 0.0, 0.5)
        assert end[3] == pytest.approx(0.8, rel=0.02)


def test_a_deterministic_repeat():
    runs = []
    for _ in range(2):
        with MujocoWorld(husky(), posture=(0.3, 0.1, -2.0)) as world:
            runs.append([_drive(world, 0.4, 0.8, 0.25) for _ in range(3)])
    assert np.array_equal(runs[0], runs[1])


MJCF = """<mujoco>
  <worldbody>
    <body name="chassis" pos="0 0 0.1">
      <geom type="box" size="0.15 0.12 0.03" mass="3"/>
      <body name="left" pos="0 0.15 0">
        <joint name="left_{kind}" type="{kind}" axis="0 1 0"/>
        <geom type="cylinder" size="0.1 0.02" euler="90 0 0" mass="0.4"/>
      </body>
      <body name="right" pos="0 {right_y} 0">
        <joint name="right_{right_kind}" type="{right_kind}" axis="0 1 0"/>
        <geom type="cylinder" size="0.1 0.02" euler="90 0 0" mass="0.4"/>
      </body>
      <geom type="sphere" size="0.03" pos="-0.12 0 -0.07" friction="0.001"
            mass="0.1"/>
    </body>
  </worldbody>
  <actuator>
    <velocity joint="right_{right_kind}" kv="1" ctrlrange="-8 8"
              forcerange="-1.5 1.5"/>
  </actuator>
</mujoco>
"""


def _mjcf(tmp_path, kind="hinge", right_y=-0.15, right_kind="hinge"):
    path = tmp_path / "robot.xml"
    path.write_text(MJCF.format(kind=kind, right_y=right_y,
                                right_kind=right_kind))
    return str(path)


def test_a_robot_of_ones_own_in_mjcf(tmp_path):
    robot = Robot(_mjcf(tmp_path), max_speed=0.5, motor_torque=1.5)
    with MujocoWorld(robot) as world:
        g = world.geometry
        assert (g.left, g.right) == (("left_hinge",), ("right_hinge",))
        assert (g.wheel_radius, g.track_width) == pytest.approx((0.1, 0.3))
        assert g.total_mass == pytest.approx(3.9)
        end = _drive(world, 0.4, 0.0, 1.5)
    assert end[3] == pytest.approx(0.4, rel=0.02)


def test_an_mjcf_velocity_servo_gives_the_limits(tmp_path):
    """Limits from the file's velocity servos: control and force ranges."""
    # only the right wheel has a servo: the left gives no limits
    with pytest.raises(ValueError, match="max_speed"):
        MujocoWorld(Robot(_mjcf(tmp_path))).__enter__()
    path = tmp_path / "both.xml"
    path.write_text(MJCF.format(kind="hinge", right_y=-0.15,
                                right_kind="hinge").replace(
        "<actuator>", '<actuator><velocity joint="left_hinge" kv="1" '
        'ctrlrange="-8 8" forcerange="-1.5 1.5"/>'))
    with MujocoWorld(Robot(str(path))) as world:
        g = world.geometry
        assert world.model.nu == 2      # the file's servos replaced by ours
    assert (g.max_speed, g.max_turn_rate, g.motor_torque) == \
        pytest.approx((0.8, 2 * 0.8 / 0.3, 1.5))
    swapped = Robot(str(path), left_wheels=("right_hinge",),
                    right_wheels=("left_hinge",))
    with pytest.raises(ValueError, match="track_width"):
        MujocoWorld(swapped).__enter__()


def test_refusals_of_an_mjcf(tmp_path):
    with pytest.raises(ValueError, match="no driven wheels found.*'left_slide"
                                         "' \\(slide"):
        MujocoWorld(Robot(_mjcf(tmp_path, kind="slide", right_kind="slide"),
                          max_speed=0.5)).__enter__()
    with pytest.raises(ValueError, match="right only"):
        MujocoWorld(Robot(_mjcf(tmp_path, kind="slide"),
                          max_speed=0.5)).__enter__()
    with pytest.raises(ValueError, match="left only"):
        MujocoWorld(Robot(_mjcf(tmp_path, right_y=0.3),
                          max_speed=0.5)).__enter__()
    with pytest.raises(ValueError, match="left_wheels: joint 'left_slide' is "
                                         "a slide joint, not a hinge"):
        MujocoWorld(Robot(_mjcf(tmp_path, kind="slide"),
                          left_wheels=("left_slide",),
                          right_wheels=("right_hinge",))).__enter__()


URDF = """<robot name="bot">
  <link name="base"><inertial><mass value="2"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.02" ixy="0" ixz="0" iyz="0"/>
  </inertial>
    <collision><origin xyz="-0.1 0 0"/><geometry><box size="0.3 0.2 0.04"/>
    </geometry></collision></link>
  <link name="skid"><contact><lateral_friction value="0.001"/></contact>
    <collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="skid_mount" type="fixed"><parent link="base"/>
    <child link="skid"/><origin xyz="-0.2 0 -0.06"/></joint>
{wheels}
</robot>
"""
WHEEL = """  <link name="{side}_wheel"><inertial><mass value="0.3"/>
    <inertia ixx="0.001" iyy="0.0015" izz="0.001" ixy="0" ixz="0" iyz="0"/>
  </inertial><collision><origin rpy="1.5708 0 0"/><geometry>
    <cylinder radius="0.08" length="0.03"/></geometry></collision></link>
  <joint name="{side}" type="continuous"><parent link="base"/>
    <child link="{side}_wheel"/><origin xyz="0 {y} 0"/><axis xyz="0 {a} 0"/>
    <limit velocity="6" effort="1"/></joint>"""


def test_a_robot_of_ones_own_in_urdf(tmp_path):
    """A right wheel whose axis points -y: its sign is -1."""
    wheels = "\n".join(WHEEL.format(side=s, y=y, a=a)
                       for s, y, a in (("left", 0.12, 1), ("right", -0.12,
                                                           -1)))
    path = tmp_path / "bot.urdf"
    path.write_text(URDF.format(wheels=wheels))
    with MujocoWorld(Robot(str(path))) as world:
        g = world.geometry
        assert g.signs == (1.0, -1.0)
        # 2 + 2 x 0.3 + 1 kg for the skid link, which has no inertial
        assert (g.total_mass, g.base_mass) == pytest.approx((3.6, 3.0))
        assert (g.max_speed, g.motor_torque) == pytest.approx((0.48, 1.0))
        end = _drive(world, 0.3, 0.0, 1.5)
    assert end[3] == pytest.approx(0.3, rel=0.02)
    assert end[7] == pytest.approx(0.3 / 0.08, rel=1e-3)


def test_urdf_optenv_reads_as_its_default(tmp_path):
    text = pathlib.Path(model_path(husky())).read_text()
    assert "$(optenv" in text       # as pybullet_data ships it
    with MujocoWorld(husky(), ground=False) as world:
        model = world.model
    assert model.nbody == 6         # world, base, four wheels
