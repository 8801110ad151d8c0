<?xml version="1.0"?>
<!-- sqd_humanoid: the built-in robot of the sqd project. Figures and sources: README.md next to this file. -->
<robot name="sqd_humanoid">
  <material name="grey"><color rgba="0.7 0.7 0.72 1"/></material>
  <material name="dark"><color rgba="0.25 0.25 0.3 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.15 1"/></material>
  <link name="WAIST">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.086667" ixy="0" ixz="0" iyy="0.054667" iyz="0" izz="0.098667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><box size="0.2 0.28 0.16"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><box size="0.2 0.28 0.16"/></geometry>
    </collision>
  </link>
  <joint name="CHEST_FIXED" type="fixed">
    <parent link="WAIST"/>
    <child link="CHEST"/>
    <origin xyz="0 0 0.16" rpy="0 0 0"/>
  </joint>
  <link name="CHEST">
    <inertial>
      <origin xyz="0 0 0.22" rpy="0 0 0"/>
      <mass value="17.2"/>
      <inertia ixx="0.395027" ixy="0" ixz="0" iyy="0.311893" iyz="0" izz="0.248253"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.22" rpy="0 0 0"/>
      <geometry><box size="0.24 0.34 0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.22" rpy="0 0 0"/>
      <geometry><box size="0.24 0.34 0.4"/></geometry>
    </collision>
  </link>
  <joint name="HEAD_FIXED" type="fixed">
    <parent link="CHEST"/>
    <child link="HEAD"/>
    <origin xyz="0 0 0.44" rpy="0 0 0"/>
  </joint>
  <link name="HEAD">
    <inertial>
      <origin xyz="0 0 0.133" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.01728" ixy="0" ixz="0" iyy="0.01728" iyz="0" izz="0.01728"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.133" rpy="0 0 0"/>
      <geometry><sphere radius="0.12"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.133" rpy="0 0 0"/>
      <geometry><sphere radius="0.12"/></geometry>
    </collision>
  </link>
  <joint name="L_ARM_FIXED" type="fixed">
    <parent link="CHEST"/>
    <child link="L_ARM"/>
    <origin xyz="0 0.22 0.4" rpy="0 0 0"/>
  </joint>
  <link name="L_ARM">
    <inertial>
      <origin xyz="0 0 -0.28" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.122025" ixy="0" ixz="0" iyy="0.122025" iyz="0" izz="0.00405"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.32" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.6"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.32" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.6"/></geometry>
    </collision>
  </link>
  <joint name="R_ARM_FIXED" type="fixed">
    <parent link="CHEST"/>
    <child link="R_ARM"/>
    <origin xyz="0 -0.22 0.4" rpy="0 0 0"/>
  </joint>
  <link name="R_ARM">
    <inertial>
      <origin xyz="0 0 -0.28" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.122025" ixy="0" ixz="0" iyy="0.122025" iyz="0" izz="0.00405"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.32" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.6"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.32" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.6"/></geometry>
    </collision>
  </link>
  <joint name="L_HIP_Y" type="revolute">
    <parent link="WAIST"/>
    <child link="L_HIP_Y_LINK"/>
    <origin xyz="0 0.095 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.524" upper="0.785" effort="120" velocity="6"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="L_HIP_Y_LINK">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001158" ixy="0" ixz="0" iyy="0.001158" iyz="0" izz="0.00125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="L_HIP_R" type="revolute">
    <parent link="L_HIP_Y_LINK"/>
    <child link="L_HIP_R_LINK"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.349" upper="0.785" effort="250" velocity="6"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="L_HIP_R_LINK">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00164" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.00164"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.1"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="L_HIP_P" type="revolute">
    <parent link="L_HIP_R_LINK"/>
    <child link="L_THIGH"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="0.785" effort="300" velocity="8"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="L_THIGH">
    <inertial>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.067875" ixy="0" ixz="0" iyy="0.067875" iyz="0" izz="0.009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.28"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="L_KNEE" type="revolute">
    <parent link="L_THIGH"/>
    <child link="L_SHANK"/>
    <origin xyz="0 0 -0.39" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.618" effort="350" velocity="10"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="L_SHANK">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.26"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="L_ANKLE_P" type="revolute">
    <parent link="L_SHANK"/>
    <child link="L_ANKLE_P_LINK"/>
    <origin xyz="0 0 -0.36" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.9" effort="300" velocity="10"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="L_ANKLE_P_LINK">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00036" ixy="0" ixz="0" iyy="0.00036" iyz="0" izz="0.00036"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.06"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="L_ANKLE_R" type="revolute">
    <parent link="L_ANKLE_P_LINK"/>
    <child link="L_FOOT"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.611" upper="0.785" effort="200" velocity="8"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="L_FOOT">
    <inertial>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.001473" ixy="0" ixz="0" iyy="0.007161" iyz="0" izz="0.007854"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.093" rpy="0 0 0"/>
      <geometry><box size="0.25 0.1 0.03"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.093" rpy="0 0 0"/>
      <geometry><box size="0.25 0.1 0.03"/></geometry>
    </collision>
  </link>
  <joint name="L_SOLE_FIXED" type="fixed">
    <parent link="L_FOOT"/>
    <child link="L_SOLE"/>
    <origin xyz="0 0 -0.108" rpy="0 0 0"/>
  </joint>
  <link name="L_SOLE">
  </link>
  <joint name="R_HIP_Y" type="revolute">
    <parent link="WAIST"/>
    <child link="R_HIP_Y_LINK"/>
    <origin xyz="0 -0.095 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785" upper="0.524" effort="120" velocity="6"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="R_HIP_Y_LINK">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001158" ixy="0" ixz="0" iyy="0.001158" iyz="0" izz="0.00125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="R_HIP_R" type="revolute">
    <parent link="R_HIP_Y_LINK"/>
    <child link="R_HIP_R_LINK"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785" upper="0.349" effort="250" velocity="6"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="R_HIP_R_LINK">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00164" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.00164"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.1"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="R_HIP_P" type="revolute">
    <parent link="R_HIP_R_LINK"/>
    <child link="R_THIGH"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="0.785" effort="300" velocity="8"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="R_THIGH">
    <inertial>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.067875" ixy="0" ixz="0" iyy="0.067875" iyz="0" izz="0.009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.28"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="R_KNEE" type="revolute">
    <parent link="R_THIGH"/>
    <child link="R_SHANK"/>
    <origin xyz="0 0 -0.39" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.618" effort="350" velocity="10"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="R_SHANK">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.034275" ixy="0" ixz="0" iyy="0.034275" iyz="0" izz="0.00375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.26"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="R_ANKLE_P" type="revolute">
    <parent link="R_SHANK"/>
    <child link="R_ANKLE_P_LINK"/>
    <origin xyz="0 0 -0.36" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.9" effort="300" velocity="10"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="R_ANKLE_P_LINK">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00036" ixy="0" ixz="0" iyy="0.00036" iyz="0" izz="0.00036"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.06"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="R_ANKLE_R" type="revolute">
    <parent link="R_ANKLE_P_LINK"/>
    <child link="R_FOOT"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785" upper="0.611" effort="200" velocity="8"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="R_FOOT">
    <inertial>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.001473" ixy="0" ixz="0" iyy="0.007161" iyz="0" izz="0.007854"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.093" rpy="0 0 0"/>
      <geometry><box size="0.25 0.1 0.03"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.093" rpy="0 0 0"/>
      <geometry><box size="0.25 0.1 0.03"/></geometry>
    </collision>
  </link>
  <joint name="R_SOLE_FIXED" type="fixed">
    <parent link="R_FOOT"/>
    <child link="R_SOLE"/>
    <origin xyz="0 0 -0.108" rpy="0 0 0"/>
  </joint>
  <link name="R_SOLE">
  </link>
</robot>
