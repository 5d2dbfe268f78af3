<?xml version="1.0"?>
<!--
  A RIKO-106-like 6-axis industrial arm for forcectl. Nemec and
  Zlajpah (1994) give only the drive of the third joint (gear n = 1/70,
  H_eff, B_eff, motor constants: models/riko106_joint.toml); EVERY number in
  this file is ASSUMED: a PUMA-like 6R geometry (shoulder offset, elbow
  offset, spherical wrist) of a PUMA-class arm of the early 1990s. See
  models/README.md.

  Standard DH (ASSUMED), F_i = F_(i-1) Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i):
     i    d [m]   a [m]   alpha
     1    0.60    0       pi/2
     2    0       0.45    0
     3    0.14    0.025   -pi/2
     4    0.42    0       pi/2
     5    0       0       -pi/2
     6    0.10    0       0
  Link frame i is L_i = F_(i-1) Tz(d_i) Rz(q_i), so joint i's origin in link
  i-1 is Tx(a_(i-1)) Rx(alpha_(i-1)) Tz(d_i), as in models/ur3.urdf; `flange`
  is DH frame 6.
  Masses, centres of mass (link frame), inertias (uniform solid cylinders
  about the centre of mass), limits: ASSUMED, PUMA-560-class, except joint 3's
  lower limit, -60 deg (PUMA 560: -45 deg): the deburring task of models/
  programs/deburring.rrl reaches -45.2 deg, and the RIKO 106 ran that task.
-->
<robot name="riko106">
  <link name="base_link"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.6" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="200" velocity="2.0"/>
  </joint>

  <link name="link_1">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="12.0"/>
      <!-- cylinder r = 0.1 m, h = 0.5 m, axis z -->
      <inertia ixx="0.28" ixy="0" ixz="0" iyy="0.28" iyz="0" izz="0.06"/>
    </inertial>
  </link>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" effort="300" velocity="2.0"/>
  </joint>

  <link name="link_2">
    <inertial>
      <origin xyz="0.2 0 0.06" rpy="0 0 0"/>
      <mass value="17.0"/>
      <!-- cylinder r = 0.07 m, h = 0.55 m, axis x -->
      <inertia ixx="0.04165" ixy="0" ixz="0" iyy="0.449367" iyz="0" izz="0.449367"/>
    </inertial>
  </link>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.45 0 0.14" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0471975511965976" upper="3.9269908169872414" effort="150" velocity="2.5"/>
  </joint>

  <link name="link_3">
    <inertial>
      <origin xyz="0.025 0.18 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <!-- cylinder r = 0.05 m, h = 0.45 m, axis y -->
      <inertia ixx="0.0875" ixy="0" ixz="0" iyy="0.00625" iyz="0" izz="0.0875"/>
    </inertial>
  </link>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.025 0.42 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9198621771937625" upper="2.9670597283903604" effort="30" velocity="4.0"/>
  </joint>

  <link name="link_4">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="1.2"/>
      <!-- cylinder r = 0.045 m, h = 0.12 m, axis z -->
      <inertia ixx="0.0020475" ixy="0" ixz="0" iyy="0.0020475" iyz="0" izz="0.001215"/>
    </inertial>
  </link>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="30" velocity="4.0"/>
  </joint>

  <link name="link_5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <!-- cylinder r = 0.04 m, h = 0.09 m, axis y -->
      <inertia ixx="0.000645" ixy="0" ixz="0" iyy="0.00048" iyz="0" izz="0.000645"/>
    </inertial>
  </link>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0.1 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" effort="15" velocity="5.0"/>
  </joint>

  <link name="link_6">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.2"/>
      <!-- cylinder r = 0.03 m, h = 0.03 m, axis z -->
      <inertia ixx="6e-05" ixy="0" ixz="0" iyy="6e-05" iyz="0" izz="9e-05"/>
    </inertial>
  </link>

  <!-- DH frame 6 is link_6 itself (a6 = 0, alpha6 = 0). -->
  <joint name="flange_joint" type="fixed">
    <parent link="link_6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="flange"/>
</robot>
