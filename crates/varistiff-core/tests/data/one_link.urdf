<?xml version="1.0"?>
<!-- One link: the paper's single joint as a pendulum. Mass 1 kg, centre of mass 0.3 m
     below the y axis at q = 0, J_q = 0.5 kg m^2 about the axis (0.41 isotropic about the
     centre of mass + m l^2 = 0.09). g(q) = m g l sin q. -->
<robot name="one_link">
  <link name="base"/>
  <link name="link">
    <inertial>
      <origin xyz="0 0 -0.3"/>
      <mass value="1.0"/>
      <inertia ixx="0.41" ixy="0" ixz="0" iyy="0.41" iyz="0" izz="0.41"/>
    </inertial>
  </link>
  <joint name="joint" type="continuous">
    <parent link="base"/>
    <child link="link"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
