<?xml version="1.0"?>
<!-- A two-wheel differential-drive robot with a passive swivel caster at
     the rear, shipped with mrac_control (mrac_control.twr.physics.caster_robot).

     6.0 kg: chassis 4.5 kg, two driven wheels 0.5 kg each (radius 0.1 m,
     width 0.04 m, track 0.4 m), caster fork 0.2 kg, caster wheel 0.3 kg
     (a sphere of radius 0.04 m). The base frame is at the axle's
     midpoint, x forward, z up; the chassis' centre of mass sits 8 cm
     behind the axle and 2 cm above it. The wheel motors' limits are the
     joints': 10 rad/s (1 m/s at the rim) and 2 N m each. -->
<robot name="caster_robot">
  <link name="base_link">
    <inertial>
      <origin xyz="-0.08 0 0.02" rpy="0 0 0"/>
      <mass value="4.5"/>
      <!-- a 0.36 x 0.30 x 0.06 m box -->
      <inertia ixx="0.0351" ixy="0" ixz="0" iyy="0.04995" iyz="0" izz="0.08235"/>
    </inertial>
    <visual>
      <origin xyz="-0.08 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.36 0.30 0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.08 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.36 0.30 0.06"/></geometry>
    </collision>
  </link>

  <link name="left_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <!-- a solid disc spinning about y: m r^2 / 2 and m (3 r^2 + h^2) / 12 -->
      <inertia ixx="0.001317" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.001317"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0.2 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="2.0" velocity="10.0"/>
  </joint>

  <link name="right_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001317" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.001317"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel_link"/>
    <origin xyz="0 -0.2 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="2.0" velocity="10.0"/>
  </joint>

  <!-- the caster: a fork swivelling about z, its wheel 3 cm behind the
       swivel axis (the trail that aligns it with the motion) -->
  <link name="caster_fork_link">
    <inertial>
      <origin xyz="-0.015 0 -0.03" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="caster_swivel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="caster_fork_link"/>
    <origin xyz="-0.22 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="caster_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <!-- a solid sphere: 2 m r^2 / 5 -->
      <inertia ixx="0.000192" ixy="0" ixz="0" iyy="0.000192" iyz="0" izz="0.000192"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.04"/></geometry>
    </visual>
    <collision>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="caster_wheel_joint" type="continuous">
    <parent link="caster_fork_link"/>
    <child link="caster_wheel_link"/>
    <origin xyz="-0.03 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
