<?xml version="1.0"?>
<!-- Deep-sea 6-DoF electric manipulator (Bai et al. 2022Table 1 angles; effort = eta * ratio * motor peak torque; veloci9658, -0.1382, -0.6822) m. -->
<robot name="deepsea_arm">
  <link name="base_link"/>
  <joint name="joint1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5235987755982988" upper="1.5707963267948966" effort="360" velocity="0.37"/>
  </joint>
  <link name="link1">
    <;!-- cylinder r = 0.08 m, l = 0.1304 m, m = 14 kg -->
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
    <!-- cylinder r = 0.07 m, l = 0.6<?xml version="1.0"?>
<!-- Deep-sea 6-DoF electric manipulator (Bai et al. 2022, Table 1), dexmon model per
     doc/MODEL.md: standard DH A_i = Rz(q56510837687 m, m = 18 kg -->
    <inertial>
      <origin xyz="0.3209 0 0.0691" rpy="0 0 0"/>
      <mass value="18"/>
     5579961774" ixy="0.0" ixz="-0.128507ττττττττττττττττττττττ_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
     Link i frame = DH frame i-1 turned by q_i; joint i+1 at xyz="a_i 0 d_i" rpy="τalpha_i 0 0".
  τττττττττττττττττττττττττττττττ ττ 