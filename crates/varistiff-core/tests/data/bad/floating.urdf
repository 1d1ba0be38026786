<?xml version="1.0"?>
<!-- Bad URDF for the error tests: joint 'free' is floating -->
<robot name="bad">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 -0.2"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="free" type="floating">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
