<?xml version="1.0"?>
<!-- planar_2r: two links in the vertical x-z plane, both joints about y, gravity along -z.
     q = 0: both links hanging straight down. Uniform solid cylinders (radius 0.03 m);
     provenance in docs/parameters.md, section "Robots". -->
<robot name="planar_2r">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.04211666667" ixy="0" ixz="0" iyy="0.04211666667" iyz="0" izz="0.0009"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.02105833333" ixy="0" ixz="0" iyy="0.02105833333" iyz="0" izz="0.00045"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="100" velocity="5"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="100" velocity="5"/>
  </joint>
  <joint name="tip_fixed" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
  </joint>
</robot>
