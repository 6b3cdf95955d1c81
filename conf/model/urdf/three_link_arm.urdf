<?xml version="1.0"?>
<!-- A 3-joint right arm for the URDF model plugin (conf/model/urdf_example.yaml).
     Metres and radians, as URDF requires. Base frame: the torso centre, x forward,
     y to the body's left, z up; the arm hangs along -y (reaching to the right) at zero.
       shoulder_yaw    revolute about z at the shoulder (20 cm right, 30 cm up)
       shoulder_pitch  revolute about -x (positive raises the arm sideways)
       reach           prismatic along -y: the forearm telescopes 0..20 cm
     The hand is 30 cm + reach + 5 cm from the shoulder; with the example's 3 cm tool
     the seed's target (41, -55, 32) cm is within reach.
     Inertials (kg, m, kg m^2): de Leva 1996's upper arm, forearm and hand of a 78.5 kg,
     175.5 cm man (masses 2.71, 1.62, 0.61 % of body mass; centres of mass and radii of
     gyration as shares of 32.6, 25.6 and 8.8 cm segments), long axes along -y. -->
<robot name="three_link_arm">
  <link name="torso"/>
  <link name="shoulder"/>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 -0.1882 0" rpy="0 0 0"/>
      <mass value="2.127"/>
      <inertia ixx="0.01843" ixy="0" ixz="0" iyy="0.00563" iyz="0" izz="0.01634"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0 -0.1171 0" rpy="0 0 0"/>
      <mass value="1.272"/>
      <inertia ixx="0.00635" ixy="0" ixz="0" iyy="0.00122" iyz="0" izz="0.00585"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0 -0.0695 0" rpy="0 0 0"/>
      <mass value="0.479"/>
      <inertia ixx="0.00146" ixy="0" ixz="0" iyy="0.00059" iyz="0" izz="0.00097"/>
    </inertial>
  </link>

  <joint name="shoulder_yaw" type="revolute">
    <parent link="torso"/>
    <child link="shoulder"/>
    <origin xyz="0 -0.2 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="50" velocity="3"/>
  </joint>

  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5235987755982988" upper="2.0943951023931953" effort="50" velocity="3"/>
  </joint>

  <joint name="reach" type="prismatic">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 -0.3 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.2" effort="100" velocity="0.5"/>
  </joint>

  <joint name="wrist_fixed" type="fixed">
    <parent link="forearm"/>
    <child link="hand"/>
    <origin xyz="0 -0.05 0" rpy="0 0 0"/>
  </joint>
</robot>
