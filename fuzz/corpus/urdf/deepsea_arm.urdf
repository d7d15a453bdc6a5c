<?xml version="1.0"?>
<!-- Deep-sea 6-DoF electric manipulator (Bai et al. 2022, Table 1), dexmon model per
     doc/MODEL.md: standard DH A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
     Link i frame = DH frame i-1 turned by q_i; joint i+1 at xyz="a_i 0 d_i" rpy="alpha_i 0 0".
     Link i: solid cylinder from its origin to (a_i, 0, d_i), COM at the midpoint,
     I = I_t (1 - u u^T) + I_a u u^T, I_a = m r^2/2, I_t = m (3 r^2 + l^2)/12 (radii in the comment
     of each link; hydrodynamic radius and volume live in deepsea_arm.yaml).
     Limits: Table 1 angles; effort = eta * ratio * motor peak torque; velocity = rated joint speed.
     Check: at q = 0 the origin of "tool" is at (0.9658, -0.1382, -0.6822) m. -->
<robot name="deepsea_arm">
  <link name="base_link"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5235987755982988" upper="1.5707963267948966" effort="360" velocity="0.37"/>
  </joint>
  <link name="link1">
    <!-- cylinder r = 0.08 m, l = 0.1304 m, m = 14 kg -->
    <inertial>
      <origin xyz="0.0652 0 0" rpy="0 0 0"/>
      <mass value="14"/>
      <inertia ixx="0.0448" ixy="0.0" ixz="0.0" iyy="0.04223818666666667" iyz="0.0" izz="0.04223818666666667"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.1304 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5235987755982988" upper="1.5707963267948966" effort="720" velocity="0.37"/>
  </joint>
  <link name="link2">
    <!-- cylinder r = 0.07 m, l = 0.656510837687 m, m = 18 kg -->
    <inertial>
      <origin xyz="0.3209 0 0.0691" rpy="0 0 0"/>
      <mass value="18"/>
      <inertia ixx="0.07177175579961774" ixy="0.0" ixz="-0.12850747374959928" iyy="0.6685597200000001" iyz="0.0" izz="0.6408879642003824"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.6418 0 0.1382" rpy="0.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="0.5235987755982988" effort="480" velocity="0.37"/>
  </joint>
  <link name="link3">
    <!-- cylinder r = 0.065 m, l = 0.2202 m, m = 10 kg -->
    <inertial>
      <origin xyz="0.1101 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.021125" ixy="0.0" ixz="0.0" iyy="0.0509692" iyz="0.0" izz="0.0509692"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.2202 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="112.5" velocity="0.55"/>
  </joint>
  <link name="link4">
    <!-- cylinder r = 0.06 m, l = 0.44312189068 m, m = 11 kg -->
    <inertial>
      <origin xyz="0.01075 0 0.2213" rpy="0 0 0"/>
      <mass value="11"/>
      <inertia ixx="0.18949350255729924" ixy="0.0" ixz="-0.008243132184776172" iyy="0.18989392583333334" iyz="0.0" izz="0.020200423276034097"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.0215 0 0.4426" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="1.5707963267948966" effort="112.5" velocity="0.55"/>
  </joint>
  <link name="link5">
    <!-- cylinder r = 0.055 m, l = 0.0481 m, m = 6 kg -->
    <inertial>
      <origin xyz="-0.02405 0 0" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.009075" ixy="0.0" ixz="0.0" iyy="0.005694305" iyz="0.0" izz="0.005694305"/>
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="-0.0481 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="60" velocity="0.7"/>
  </joint>
  <link name="link6">
    <!-- cylinder r = 0.05 m, l = 0.2396 m, m = 6 kg -->
    <inertial>
      <origin xyz="0 0 0.1198" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.03245408" ixy="0.0" ixz="0.0" iyy="0.03245408" iyz="0.0" izz="0.0075000000000000015"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool"/>
    <origin xyz="0 0 0.2396" rpy="0.0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
