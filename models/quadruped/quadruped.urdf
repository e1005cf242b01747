<?xml version="1.0"?>
<!-- quadruped: a free-flyer test quadruped of our own making (not a real product).
     Trunk base_link (10 kg) with a fixed-joint IMU (imu_link, 0.15 kg, to be merged);
     legs lf, rf, lh, rh with hip_abduction (x), hip_flexion (y), knee (y) joints;
     rh_knee_joint is continuous; lf has a spring-loaded prismatic foot slider;
     feet lf_foot, rf_foot, lh_foot, rh_foot on fixed joints. Coordinates, in order:
     lf_hip_abduction_joint lf_hip_flexion_joint lf_knee_joint lf_foot_slider_joint
     rf_hip_abduction_joint rf_hip_flexion_joint rf_knee_joint
     lh_hip_abduction_joint lh_hip_flexion_joint lh_knee_joint
     rh_hip_abduction_joint rh_hip_flexion_joint rh_knee_joint(continuous).
     With the free flyer nq = 7 + 13 = 20, nv = 6 + 13 = 19. -->
<robot name="quadruped">
  <link name="base_link">
    <inertial>
      <origin xyz="0.012 -0.004 0.008" rpy="0 0.02 0"/>
      <mass value="10"/>
      <inertia ixx="0.05287205" ixy="-0.007546275" ixz="-0.005361375" iyy="0.2036346" iyz="-0.0008352616" izz="0.2321601"/>
    </inertial>
  </link>
  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/>
    <child link="imu_link"/>
    <origin xyz="-0.05 0.02 0.07" rpy="0 0 1.5708"/>
  </joint>
  <link name="imu_link">
    <inertial>
      <origin xyz="0.001 0 0.005" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="1.554413e-05" ixy="-2.440896e-06" ixz="3.424201e-06" iyy="2.209003e-05" iyz="1.99397e-07" izz="3.049084e-05"/>
    </inertial>
  </link>
  <joint name="lf_hip_abduction_joint" type="revolute">
    <parent link="base_link"/>
    <child link="lf_hip_link"/>
    <origin xyz="0.21 0.075 0" rpy="0 0 0.02"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="12"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>
  <link name="lf_hip_link">
    <inertial>
      <origin xyz="-0.01 0.02 0" rpy="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.0004126349" ixy="1.005484e-05" ixz="5.297617e-05" iyy="0.0005852426" iyz="-4.146612e-05" izz="0.0006812892"/>
    </inertial>
  </link>
  <joint name="lf_hip_flexion_joint" type="revolute">
    <parent link="lf_hip_link"/>
    <child link="lf_thigh_link"/>
    <origin xyz="0 0.06 0" rpy="0 0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.6" effort="30" velocity="12"/>
  </joint>
  <link name="lf_thigh_link">
    <inertial>
      <origin xyz="0.002 -0.015 -0.04" rpy="0 0 0"/>
      <mass value="1.05"/>
      <inertia ixx="0.004360449" ixy="-6.078249e-05" ixz="0.0002624876" iyy="0.004337735" iyz="0.0006675087" izz="0.0004893159"/>
    </inertial>
  </link>
  <joint name="lf_knee_joint" type="revolute">
    <parent link="lf_thigh_link"/>
    <child link="lf_shank_link"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.5" effort="45" velocity="10"/>
  </joint>
  <link name="lf_shank_link">
    <inertial>
      <origin xyz="0.005 0 -0.1" rpy="0 -0.1 0"/>
      <mass value="0.28"/>
      <inertia ixx="0.0009183618" ixy="-2.218394e-05" ixz="-0.0001605156" iyy="0.0009390834" iyz="-0.0001147199" izz="8.038817e-05"/>
    </inertial>
  </link>
  <joint name="lf_foot_slider_joint" type="prismatic">
    <parent link="lf_shank_link"/>
    <child link="lf_slider_link"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.02" upper="0.02" effort="200" velocity="1"/>
    <dynamics damping="50" friction="0"/>
  </joint>
  <link name="lf_slider_link">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.090361e-05" ixy="4.338034e-07" ixz="-8.30237e-07" iyy="9.971091e-06" iyz="7.31798e-07" izz="5.375296e-06"/>
    </inertial>
  </link>
  <joint name="lf_foot_joint" type="fixed">
    <parent link="lf_slider_link"/>
    <child link="lf_foot"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
  </joint>
  <link name="lf_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.619364e-06" ixy="-1.033169e-06" ixz="2.495634e-06" iyy="9.565643e-06" iyz="6.368356e-08" izz="1.014833e-05"/>
    </inertial>
  </link>
  <joint name="rf_hip_abduction_joint" type="revolute">
    <parent link="base_link"/>
    <child link="rf_hip_link"/>
    <origin xyz="0.21 -0.075 0" rpy="0 0 -0.03"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="12"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>
  <link name="rf_hip_link">
    <inertial>
      <origin xyz="-0.01 -0.02 0" rpy="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.0004155321" ixy="2.434718e-05" ixz="6.015822e-05" iyy="0.0005823454" iyz="3.011482e-05" izz="0.0006812892"/>
    </inertial>
  </link>
  <joint name="rf_hip_flexion_joint" type="revolute">
    <parent link="rf_hip_link"/>
    <child link="rf_thigh_link"/>
    <origin xyz="0 -0.06 0" rpy="0 0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.6" effort="30" velocity="12"/>
  </joint>
  <link name="rf_thigh_link">
    <inertial>
      <origin xyz="0.002 0.015 -0.04" rpy="0 0 0"/>
      <mass value="1.05"/>
      <inertia ixx="0.004313402" ixy="5.049451e-05" ixz="-0.0005017072" iyy="0.004384782" iyz="0.0005125988" izz="0.0004893159"/>
    </inertial>
  </link>
  <joint name="rf_knee_joint" type="revolute">
    <parent link="rf_thigh_link"/>
    <child link="rf_shank_link"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.5" effort="45" velocity="10"/>
  </joint>
  <link name="rf_shank_link">
    <inertial>
      <origin xyz="0.005 0 -0.1" rpy="0 -0.1 0"/>
      <mass value="0.28"/>
      <inertia ixx="0.0009076455" ixy="-1.245905e-05" ixz="-0.0001872485" iyy="0.0009497997" iyz="-6.216046e-05" izz="8.038817e-05"/>
    </inertial>
  </link>
  <joint name="rf_foot_joint" type="fixed">
    <parent link="rf_shank_link"/>
    <child link="rf_foot"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
  </joint>
  <link name="rf_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.619364e-06" ixy="-1.033169e-06" ixz="2.495634e-06" iyy="9.565643e-06" iyz="6.368356e-08" izz="1.014833e-05"/>
    </inertial>
  </link>
  <joint name="lh_hip_abduction_joint" type="revolute">
    <parent link="base_link"/>
    <child link="lh_hip_link"/>
    <origin xyz="-0.21 0.075 0" rpy="0.01 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="12"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>
  <link name="lh_hip_link">
    <inertial>
      <origin xyz="0.01 0.02 0" rpy="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.0004155321" ixy="-2.434718e-05" ixz="6.015822e-05" iyy="0.0005823454" iyz="-3.011482e-05" izz="0.0006812892"/>
    </inertial>
  </link>
  <joint name="lh_hip_flexion_joint" type="revolute">
    <parent link="lh_hip_link"/>
    <child link="lh_thigh_link"/>
    <origin xyz="0 0.06 0" rpy="0 -0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.6" effort="30" velocity="12"/>
  </joint>
  <link name="lh_thigh_link">
    <inertial>
      <origin xyz="0.002 -0.015 -0.04" rpy="0 0 0"/>
      <mass value="1.05"/>
      <inertia ixx="0.004360449" ixy="-6.078249e-05" ixz="0.0002624876" iyy="0.004337735" iyz="0.0006675087" izz="0.0004893159"/>
    </inertial>
  </link>
  <joint name="lh_knee_joint" type="revolute">
    <parent link="lh_thigh_link"/>
    <child link="lh_shank_link"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.5" effort="45" velocity="10"/>
  </joint>
  <link name="lh_shank_link">
    <inertial>
      <origin xyz="0.005 0 -0.1" rpy="0 -0.1 0"/>
      <mass value="0.28"/>
      <inertia ixx="0.0009183618" ixy="-2.218394e-05" ixz="-0.0001605156" iyy="0.0009390834" iyz="-0.0001147199" izz="8.038817e-05"/>
    </inertial>
  </link>
  <joint name="lh_foot_joint" type="fixed">
    <parent link="lh_shank_link"/>
    <child link="lh_foot"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
  </joint>
  <link name="lh_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.619364e-06" ixy="-1.033169e-06" ixz="2.495634e-06" iyy="9.565643e-06" iyz="6.368356e-08" izz="1.014833e-05"/>
    </inertial>
  </link>
  <joint name="rh_hip_abduction_joint" type="revolute">
    <parent link="base_link"/>
    <child link="rh_hip_link"/>
    <origin xyz="-0.21 -0.075 0" rpy="-0.02 0.01 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="12"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>
  <link name="rh_hip_link">
    <inertial>
      <origin xyz="0.01 -0.02 0" rpy="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.0004126349" ixy="-1.005484e-05" ixz="5.297617e-05" iyy="0.0005852426" iyz="4.146612e-05" izz="0.0006812892"/>
    </inertial>
  </link>
  <joint name="rh_hip_flexion_joint" type="revolute">
    <parent link="rh_hip_link"/>
    <child link="rh_thigh_link"/>
    <origin xyz="0 -0.06 0" rpy="0 -0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.6" effort="30" velocity="12"/>
  </joint>
  <link name="rh_thigh_link">
    <inertial>
      <origin xyz="0.002 0.015 -0.04" rpy="0 0 0"/>
      <mass value="1.05"/>
      <inertia ixx="0.004313402" ixy="5.049451e-05" ixz="-0.0005017072" iyy="0.004384782" iyz="0.0005125988" izz="0.0004893159"/>
    </inertial>
  </link>
  <joint name="rh_knee_joint" type="continuous">
    <parent link="rh_thigh_link"/>
    <child link="rh_shank_link"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="45" velocity="10"/>
  </joint>
  <link name="rh_shank_link">
    <inertial>
      <origin xyz="0.005 0 -0.1" rpy="0 -0.1 0"/>
      <mass value="0.28"/>
      <inertia ixx="0.0009076455" ixy="-1.245905e-05" ixz="-0.0001872485" iyy="0.0009497997" iyz="-6.216046e-05" izz="8.038817e-05"/>
    </inertial>
  </link>
  <joint name="rh_foot_joint" type="fixed">
    <parent link="rh_shank_link"/>
    <child link="rh_foot"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
  </joint>
  <link name="rh_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.619364e-06" ixy="-1.033169e-06" ixz="2.495634e-06" iyy="9.565643e-06" iyz="6.368356e-08" izz="1.014833e-05"/>
    </inertial>
  </link>
</robot>
