<?xml version="1.0"?>
<!-- Test tree with a branch: a torso turning about z carries two 2-link arms. Arbitrary
     origins (xyz and rpy), a non-unit axis, off-diagonal inertias, inertial frames with
     rpy, and fixed joints: one shoulder plate with mass (merged into the torso), a massless
     tool frame, and a fixed pedestal between the world and the torso. -->
<robot name="branched">
  <link name="world"/>
  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="5.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0.02 -0.01 0.15" rpy="0.1 -0.2 0.3"/>
      <mass value="4.0"/>
      <inertia ixx="0.06" ixy="0.004" ixz="-0.002" iyy="0.05" iyz="0.001" izz="0.03"/>
    </inertial>
  </link>
  <link name="shoulder_plate">
    <inertial>
      <origin xyz="0.01 0.02 0.0" rpy="0 0 0.5"/>
      <mass value="0.7"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.003" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="left_upper">
    <inertial>
      <origin xyz="0.0 0.01 -0.15" rpy="0.3 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.012" ixy="0.0005" ixz="0.0003" iyy="0.011" iyz="-0.0004" izz="0.002"/>
    </inertial>
  </link>
  <link name="left_fore">
    <inertial>
      <origin xyz="0.01 0 -0.12"/>
      <mass value="0.9"/>
      <inertia ixx="0.006" ixy="0" ixz="0.0002" iyy="0.0055" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="left_tool"/>
  <link name="right_upper">
    <inertial>
      <origin xyz="0.0 -0.01 -0.14" rpy="0 0.2 -0.1"/>
      <mass value="1.4"/>
      <inertia ixx="0.011" ixy="-0.0004" ixz="0.0002" iyy="0.012" iyz="0.0003" izz="0.0025"/>
    </inertial>
  </link>
  <link name="right_fore">
    <inertial>
      <origin xyz="-0.01 0.005 -0.11"/>
      <mass value="0.8"/>
      <inertia ixx="0.005" ixy="0.0001" ixz="0" iyy="0.0052" iyz="0.0001" izz="0.0009"/>
    </inertial>
  </link>
  <joint name="pedestal_fixed" type="fixed">
    <parent link="world"/>
    <child link="pedestal"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.2"/>
  </joint>
  <joint name="torso_yaw" type="continuous">
    <parent link="pedestal"/>
    <child link="torso"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 2"/>
  </joint>
  <joint name="plate_fixed" type="fixed">
    <parent link="torso"/>
    <child link="shoulder_plate"/>
    <origin xyz="0 0 0.3" rpy="0.05 0 0"/>
  </joint>
  <joint name="left_shoulder" type="revolute">
    <parent link="shoulder_plate"/>
    <child link="left_upper"/>
    <origin xyz="0 0.2 0" rpy="0.3 0.1 -0.2"/>
    <axis xyz="0 1 0.2"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <joint name="left_elbow" type="revolute">
    <parent link="left_upper"/>
    <child link="left_fore"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0.4"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <joint name="left_tool_fixed" type="fixed">
    <parent link="left_fore"/>
    <child link="left_tool"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
  </joint>
  <joint name="right_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="right_upper"/>
    <origin xyz="0 -0.2 0.3" rpy="-0.3 0.1 0.2"/>
    <axis xyz="0.1 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <joint name="right_elbow" type="revolute">
    <parent link="right_upper"/>
    <child link="right_fore"/>
    <origin xyz="0 0 -0.28" rpy="0.2 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
</robot>
