<?xml version="1.0"?>
<!-- arm7: a seven-joint serial arm with LWR-class (KUKA LWR 4 / DLR LWR III) geometry,
     masses and inertias. Axes z, -y, z, y, z, -y, z; q = 0 is the arm pointing straight up.
     Each link is a uniform solid cylinder between its joint and the next; provenance in
     docs/parameters.md, section "Robots". -->
<robot name="arm7">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.055"/>
      <mass value="1.6"/>
      <inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0049" iyz="0" izz="0.0058"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="2.7"/>
      <inertia ixx="0.01143" ixy="0" ixz="0" iyy="0.01143" iyz="0" izz="0.00486"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="2.7"/>
      <inertia ixx="0.01143" ixy="0" ixz="0" iyy="0.01143" iyz="0" izz="0.00486"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="2.7"/>
      <inertia ixx="0.01143" ixy="0" ixz="0" iyy="0.01143" iyz="0" izz="0.00486"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="2.7"/>
      <inertia ixx="0.01143" ixy="0" ixz="0" iyy="0.01143" iyz="0" izz="0.00486"/>
    </inertial>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.095"/>
      <mass value="1.7"/>
      <inertia ixx="0.00664417" ixy="0" ixz="0" iyy="0.00664417" iyz="0" izz="0.00306"/>
    </inertial>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.039"/>
      <mass value="1.6"/>
      <inertia ixx="0.0022512" ixy="0" ixz="0" iyy="0.0022512" iyz="0" izz="0.00288"/>
    </inertial>
  </link>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.3"/>
      <inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.00016" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <link name="flange"/>
  <joint name="a1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="176" velocity="1.9"/>
  </joint>
  <joint name="a2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.96" upper="2.96" effort="176" velocity="1.9"/>
  </joint>
  <joint name="a3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="100" velocity="1.9"/>
  </joint>
  <joint name="a4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.96" upper="2.96" effort="100" velocity="1.9"/>
  </joint>
  <joint name="a5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="100" velocity="1.9"/>
  </joint>
  <joint name="a6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.96" upper="2.96" effort="30" velocity="1.9"/>
  </joint>
  <joint name="a7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="30" velocity="1.9"/>
  </joint>
  <joint name="flange_fixed" type="fixed">
    <parent link="link7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
</robot>
