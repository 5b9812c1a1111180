<?xml version="1.0"?>
<!--
  Unitree Go2 for the stairdog simulator, written by the stairdog project.

  Every number (masses, centres of mass, inertia tensors, joint origins, axes, limits, collision
  primitives) is taken from the facts of Unitree's official model, go2_description (BSD-3-Clause,
  Unitree Robotics). Its mesh visuals are replaced here by primitives with one material each,
  so the file needs no mesh files and parses with urdf-rs.

  Units: metres, kilograms, kg m^2, radians, N m, rad/s. Frame: x forward, y left, z up.
  Legs: FL, FR (front), RL, RR (rear); L legs at +y. Each leg is hip (abduction, about x),
  thigh (about y) and calf (knee, about y). Fixed children (rotors, head, calf sub-colliders,
  feet, imu) are rigidly attached and merged into their moving parent by the simulator.
  Inertia tensors are about the link's centre of mass, in the link frame.
-->
<robot name="go2">
  <material name="shell"><color rgba="0.72 0.74 0.78 1"/></material>
  <material name="joint_dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="rubber"><color rgba="0.02 0.02 0.02 1"/></material>

  <!-- ======================= trunk ======================= -->
  <!-- base: the trunk, 6.921 kg; collision box 0.3762 x 0.0935 x 0.114 m. -->
  <link name="base">
    <inertial>
      <origin xyz="0.021112 0 -0.005366" rpy="0 0 0"/>
      <mass value="6.921"/>
      <inertia ixx="0.02448" ixy="0.00012166" ixz="0.0014849" iyy="0.098077" iyz="-3.12e-5" izz="0.107"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.3762 0.0935 0.114"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.3762 0.0935 0.114"/>
      </geometry>
    </collision>
  </link>

  <!-- head: an upright cylinder (r 0.05, length 0.09) with a sphere (r 0.047) below it; 1 g each. -->
  <link name="Head_upper">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="9.6e-6" ixy="0" ixz="0" iyy="9.6e-6" iyz="0" izz="9.6e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.09"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.09"/>
      </geometry>
    </collision>
  </link>
  <joint name="Head_upper_joint" type="fixed">
    <origin xyz="0.285 0 0.01" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="Head_upper"/>
  </joint>
  <link name="Head_lower">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="9.6e-6" ixy="0" ixz="0" iyy="9.6e-6" iyz="0" izz="9.6e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.047"/>
      </geometry>
      <material name="joint_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.047"/>
      </geometry>
    </collision>
  </link>
  <joint name="Head_lower_joint" type="fixed">
    <origin xyz="0.008 0 -0.07" rpy="0 0 0"/>
    <parent link="Head_upper"/>
    <child link="Head_lower"/>
  </joint>

  <!-- imu: a massless sensor frame on the trunk. -->
  <link name="imu"/>
  <joint name="imu_joint" type="fixed">
    <origin xyz="-0.02557 0 0.04232" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="imu"/>
  </joint>

  <!-- ======================= FL: front left leg ======================= -->
  <!-- FL hip (abduction): 0.678 kg; collision cylinder r 0.046, length 0.04, its axis along y. -->
  <joint name="FL_hip_joint" type="revolute">
    <origin xyz="0.1934 0.0465 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="FL_hip">
    <inertial>
      <origin xyz="-0.0054 0.00194 -0.000105" rpy="0 0 0"/>
      <mass value="0.678"/>
      <inertia ixx="0.00048" ixy="-3.01e-6" ixz="1.11e-6" iyy="0.000884" iyz="-1.42e-6" izz="0.000596"/>
    </inertial>
    <visual>
      <origin xyz="0 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.046" length="0.04"/>
      </geometry>
      <material name="joint_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.046" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <!-- FL hip motor rotor (0.089 kg, spins about x), fixed on the trunk. -->
  <link name="FL_hip_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="0.000111842" ixy="0" ixz="0" iyy="5.9647e-5" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="FL_hip_rotor_joint" type="fixed">
    <origin xyz="0.11215 0.04675 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FL_hip_rotor"/>
  </joint>
  <!-- FL thigh: 1.152 kg, 0.213 m long; collision box 0.213 x 0.0245 x 0.034 pitched to hang along -z. -->
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.0955 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="3.4907" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="-0.00374 -0.0223 -0.0327" rpy="0 0 0"/>
      <mass value="1.152"/>
      <inertia ixx="0.00584" ixy="8.72e-5" ixz="-0.000289" iyy="0.0058" iyz="0.000808" izz="0.00103"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <box size="0.213 0.0245 0.034"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <box size="0.213 0.0245 0.034"/>
      </geometry>
    </collision>
  </link>
  <!-- FL thigh motor rotor (spins about y), fixed on the hip. -->
  <link name="FL_thigh_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="5.9647e-5" ixy="0" ixz="0" iyy="0.000111842" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="FL_thigh_rotor_joint" type="fixed">
    <origin xyz="0 -0.00015 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh_rotor"/>
  </joint>
  <!-- FL calf (knee): 0.154 kg, 0.213 m to the foot; three collision cylinders (upper, lower, ankle). -->
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.83776" effort="45.43" velocity="15.7"/>
  </joint>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0.00548 -0.000975 -0.115" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="0.00108" ixy="3.4e-7" ixz="1.72e-5" iyy="0.0011" iyz="8.28e-6" izz="3.29e-5"/>
    </inertial>
    <visual>
      <origin xyz="0.008 0 -0.06" rpy="0 -0.21 0"/>
      <geometry>
        <cylinder radius="0.012" length="0.12"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0.008 0 -0.06" rpy="0 -0.21 0"/>
      <geometry>
        <cylinder radius="0.012" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <!-- FL calf motor rotor (spins about y), fixed on the thigh: the knee is driven through a linkage. -->
  <link name="FL_calf_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="5.9647e-5" ixy="0" ixz="0" iyy="0.000111842" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="FL_calf_rotor_joint" type="fixed">
    <origin xyz="0 -0.03235 0" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf_rotor"/>
  </joint>
  <link name="FL_calflower">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.011" length="0.065"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.011" length="0.065"/>
      </geometry>
    </collision>
  </link>
  <joint name="FL_calflower_joint" type="fixed">
    <origin xyz="0.02 0 -0.148" rpy="0 0.05 0"/>
    <parent link="FL_calf"/>
    <child link="FL_calflower"/>
  </joint>
  <link name="FL_calflower1">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0155" length="0.03"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0155" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="FL_calflower1_joint" type="fixed">
    <origin xyz="-0.01 0 -0.04" rpy="0 0.48 0"/>
    <parent link="FL_calflower"/>
    <child link="FL_calflower1"/>
  </joint>
  <!-- FL foot: 0.04 kg, a sphere of radius 0.022 m whose centre sits 2 mm behind the foot frame. -->
  <link name="FL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="9.6e-6" ixy="0" ixz="0" iyy="9.6e-6" iyz="0" izz="9.6e-6"/>
    </inertial>
    <visual>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
    </collision>
  </link>
  <joint name="FL_foot_joint" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>

  <!-- ======================= FR: front right leg ======================= -->
  <!-- FR hip (abduction): 0.678 kg; collision cylinder r 0.046, length 0.04, its axis along y. -->
  <joint name="FR_hip_joint" type="revolute">
    <origin xyz="0.1934 -0.0465 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="-0.0054 -0.00194 -0.000105" rpy="0 0 0"/>
      <mass value="0.678"/>
      <inertia ixx="0.00048" ixy="3.01e-6" ixz="1.11e-6" iyy="0.000884" iyz="1.42e-6" izz="0.000596"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.046" length="0.04"/>
      </geometry>
      <material name="joint_dark"/>
    </visual>
    <collision>
      <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.046" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <!-- FR hip motor rotor (0.089 kg, spins about x), fixed on the trunk. -->
  <link name="FR_hip_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="0.000111842" ixy="0" ixz="0" iyy="5.9647e-5" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="FR_hip_rotor_joint" type="fixed">
    <origin xyz="0.11215 -0.04675 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FR_hip_rotor"/>
  </joint>
  <!-- FR thigh: 1.152 kg, 0.213 m long; collision box 0.213 x 0.0245 x 0.034 pitched to hang along -z. -->
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.0955 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="3.4907" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="-0.00374 0.0223 -0.0327" rpy="0 0 0"/>
      <mass value="1.152"/>
      <inertia ixx="0.00584" ixy="-8.72e-5" ixz="-0.000289" iyy="0.0058" iyz="-0.000808" izz="0.00103"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <box size="0.213 0.0245 0.034"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <box size="0.213 0.0245 0.034"/>
      </geometry>
    </collision>
  </link>
  <!-- FR thigh motor rotor (spins about y), fixed on the hip. -->
  <link name="FR_thigh_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="5.9647e-5" ixy="0" ixz="0" iyy="0.000111842" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="FR_thigh_rotor_joint" type="fixed">
    <origin xyz="0 0.00015 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh_rotor"/>
  </joint>
  <!-- FR calf (knee): 0.154 kg, 0.213 m to the foot; three collision cylinders (upper, lower, ankle). -->
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.83776" effort="45.43" velocity="15.7"/>
  </joint>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0.00548 0.000975 -0.115" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="0.00108" ixy="-3.4e-7" ixz="1.72e-5" iyy="0.0011" iyz="-8.28e-6" izz="3.29e-5"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0 -0.06" rpy="0 -0.2 0"/>
      <geometry>
        <cylinder radius="0.013" length="0.12"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0.01 0 -0.06" rpy="0 -0.2 0"/>
      <geometry>
        <cylinder radius="0.013" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <!-- FR calf motor rotor (spins about y), fixed on the thigh: the knee is driven through a linkage. -->
  <link name="FR_calf_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="5.9647e-5" ixy="0" ixz="0" iyy="0.000111842" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="FR_calf_rotor_joint" type="fixed">
    <origin xyz="0 0.03235 0" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf_rotor"/>
  </joint>
  <link name="FR_calflower">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.011" length="0.065"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.011" length="0.065"/>
      </geometry>
    </collision>
  </link>
  <joint name="FR_calflower_joint" type="fixed">
    <origin xyz="0.02 0 -0.148" rpy="0 0.05 0"/>
    <parent link="FR_calf"/>
    <child link="FR_calflower"/>
  </joint>
  <link name="FR_calflower1">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0155" length="0.03"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0155" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="FR_calflower1_joint" type="fixed">
    <origin xyz="-0.01 0 -0.04" rpy="0 0.48 0"/>
    <parent link="FR_calflower"/>
    <child link="FR_calflower1"/>
  </joint>
  <!-- FR foot: 0.04 kg, a sphere of radius 0.022 m whose centre sits 2 mm behind the foot frame. -->
  <link name="FR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="9.6e-6" ixy="0" ixz="0" iyy="9.6e-6" iyz="0" izz="9.6e-6"/>
    </inertial>
    <visual>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
    </collision>
  </link>
  <joint name="FR_foot_joint" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>

  <!-- ======================= RL: rear left leg ======================= -->
  <!-- RL hip (abduction): 0.678 kg; collision cylinder r 0.046, length 0.04, its axis along y. -->
  <joint name="RL_hip_joint" type="revolute">
    <origin xyz="-0.1934 0.0465 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="RL_hip">
    <inertial>
      <origin xyz="0.0054 0.00194 -0.000105" rpy="0 0 0"/>
      <mass value="0.678"/>
      <inertia ixx="0.00048" ixy="3.01e-6" ixz="-1.11e-6" iyy="0.000884" iyz="-1.42e-6" izz="0.000596"/>
    </inertial>
    <visual>
      <origin xyz="0 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.046" length="0.04"/>
      </geometry>
      <material name="joint_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.046" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <!-- RL hip motor rotor (0.089 kg, spins about x), fixed on the trunk. -->
  <link name="RL_hip_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="0.000111842" ixy="0" ixz="0" iyy="5.9647e-5" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="RL_hip_rotor_joint" type="fixed">
    <origin xyz="-0.11215 0.04675 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RL_hip_rotor"/>
  </joint>
  <!-- RL thigh: 1.152 kg, 0.213 m long; collision box 0.213 x 0.0245 x 0.034 pitched to hang along -z. -->
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.0955 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="4.5379" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="-0.00374 -0.0223 -0.0327" rpy="0 0 0"/>
      <mass value="1.152"/>
      <inertia ixx="0.00584" ixy="8.72e-5" ixz="-0.000289" iyy="0.0058" iyz="0.000808" izz="0.00103"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <box size="0.213 0.0245 0.034"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <box size="0.213 0.0245 0.034"/>
      </geometry>
    </collision>
  </link>
  <!-- RL thigh motor rotor (spins about y), fixed on the hip. -->
  <link name="RL_thigh_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="5.9647e-5" ixy="0" ixz="0" iyy="0.000111842" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="RL_thigh_rotor_joint" type="fixed">
    <origin xyz="0 -0.00015 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh_rotor"/>
  </joint>
  <!-- RL calf (knee): 0.154 kg, 0.213 m to the foot; three collision cylinders (upper, lower, ankle). -->
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.83776" effort="45.43" velocity="15.7"/>
  </joint>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0.00548 -0.000975 -0.115" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="0.00108" ixy="3.4e-7" ixz="1.72e-5" iyy="0.0011" iyz="8.28e-6" izz="3.29e-5"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0 -0.06" rpy="0 -0.2 0"/>
      <geometry>
        <cylinder radius="0.013" length="0.12"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0.01 0 -0.06" rpy="0 -0.2 0"/>
      <geometry>
        <cylinder radius="0.013" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <!-- RL calf motor rotor (spins about y), fixed on the thigh: the knee is driven through a linkage. -->
  <link name="RL_calf_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="5.9647e-5" ixy="0" ixz="0" iyy="0.000111842" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="RL_calf_rotor_joint" type="fixed">
    <origin xyz="0 -0.03235 0" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf_rotor"/>
  </joint>
  <link name="RL_calflower">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.011" length="0.065"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.011" length="0.065"/>
      </geometry>
    </collision>
  </link>
  <joint name="RL_calflower_joint" type="fixed">
    <origin xyz="0.02 0 -0.148" rpy="0 0.05 0"/>
    <parent link="RL_calf"/>
    <child link="RL_calflower"/>
  </joint>
  <link name="RL_calflower1">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0155" length="0.03"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0155" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="RL_calflower1_joint" type="fixed">
    <origin xyz="-0.01 0 -0.04" rpy="0 0.48 0"/>
    <parent link="RL_calflower"/>
    <child link="RL_calflower1"/>
  </joint>
  <!-- RL foot: 0.04 kg, a sphere of radius 0.022 m whose centre sits 2 mm behind the foot frame. -->
  <link name="RL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="9.6e-6" ixy="0" ixz="0" iyy="9.6e-6" iyz="0" izz="9.6e-6"/>
    </inertial>
    <visual>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
    </collision>
  </link>
  <joint name="RL_foot_joint" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>

  <!-- ======================= RR: rear right leg ======================= -->
  <!-- RR hip (abduction): 0.678 kg; collision cylinder r 0.046, length 0.04, its axis along y. -->
  <joint name="RR_hip_joint" type="revolute">
    <origin xyz="-0.1934 -0.0465 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="RR_hip">
    <inertial>
      <origin xyz="0.0054 -0.00194 -0.000105" rpy="0 0 0"/>
      <mass value="0.678"/>
      <inertia ixx="0.00048" ixy="-3.01e-6" ixz="-1.11e-6" iyy="0.000884" iyz="1.42e-6" izz="0.000596"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.046" length="0.04"/>
      </geometry>
      <material name="joint_dark"/>
    </visual>
    <collision>
      <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.046" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <!-- RR hip motor rotor (0.089 kg, spins about x), fixed on the trunk. -->
  <link name="RR_hip_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="0.000111842" ixy="0" ixz="0" iyy="5.9647e-5" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="RR_hip_rotor_joint" type="fixed">
    <origin xyz="-0.11215 -0.04675 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RR_hip_rotor"/>
  </joint>
  <!-- RR thigh: 1.152 kg, 0.213 m long; collision box 0.213 x 0.0245 x 0.034 pitched to hang along -z. -->
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.0955 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="4.5379" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="-0.00374 0.0223 -0.0327" rpy="0 0 0"/>
      <mass value="1.152"/>
      <inertia ixx="0.00584" ixy="-8.72e-5" ixz="-0.000289" iyy="0.0058" iyz="-0.000808" izz="0.00103"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <box size="0.213 0.0245 0.034"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <box size="0.213 0.0245 0.034"/>
      </geometry>
    </collision>
  </link>
  <!-- RR thigh motor rotor (spins about y), fixed on the hip. -->
  <link name="RR_thigh_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="5.9647e-5" ixy="0" ixz="0" iyy="0.000111842" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="RR_thigh_rotor_joint" type="fixed">
    <origin xyz="0 0.00015 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh_rotor"/>
  </joint>
  <!-- RR calf (knee): 0.154 kg, 0.213 m to the foot; three collision cylinders (upper, lower, ankle). -->
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.83776" effort="45.43" velocity="15.7"/>
  </joint>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0.00548 0.000975 -0.115" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="0.00108" ixy="-3.4e-7" ixz="1.72e-5" iyy="0.0011" iyz="-8.28e-6" izz="3.29e-5"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0 -0.06" rpy="0 -0.2 0"/>
      <geometry>
        <cylinder radius="0.013" length="0.12"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0.01 0 -0.06" rpy="0 -0.2 0"/>
      <geometry>
        <cylinder radius="0.013" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <!-- RR calf motor rotor (spins about y), fixed on the thigh: the knee is driven through a linkage. -->
  <link name="RR_calf_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.089"/>
      <inertia ixx="5.9647e-5" ixy="0" ixz="0" iyy="0.000111842" iyz="0" izz="5.9647e-5"/>
    </inertial>
  </link>
  <joint name="RR_calf_rotor_joint" type="fixed">
    <origin xyz="0 0.03235 0" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf_rotor"/>
  </joint>
  <link name="RR_calflower">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.011" length="0.065"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.011" length="0.065"/>
      </geometry>
    </collision>
  </link>
  <joint name="RR_calflower_joint" type="fixed">
    <origin xyz="0.02 0 -0.148" rpy="0 0.05 0"/>
    <parent link="RR_calf"/>
    <child link="RR_calflower"/>
  </joint>
  <link name="RR_calflower1">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0155" length="0.03"/>
      </geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0155" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="RR_calflower1_joint" type="fixed">
    <origin xyz="-0.01 0 -0.04" rpy="0 0.48 0"/>
    <parent link="RR_calflower"/>
    <child link="RR_calflower1"/>
  </joint>
  <!-- RR foot: 0.04 kg, a sphere of radius 0.022 m whose centre sits 2 mm behind the foot frame. -->
  <link name="RR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="9.6e-6" ixy="0" ixz="0" iyy="9.6e-6" iyz="0" izz="9.6e-6"/>
    </inertial>
    <visual>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
    </collision>
  </link>
  <joint name="RR_foot_joint" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
</robot>
