<?xml version="1.0"?>
<!-- arm7: a fixed-base 7-DoF test arm of our own making (not a real product).
     Exercises: full (non-diagonal) inertias, inertial frames with rpy, joint origins with rpy,
     non-axis-aligned axes, a continuous joint, a prismatic joint, a fixed tool link whose mass
     must be merged, damping/friction (ignored by our dynamics). Coordinates, in order:
     shoulder_pan_joint shoulder_lift_joint upper_arm_roll_joint(continuous) elbow_joint
     forearm_slide_joint(prismatic) wrist_pitch_joint wrist_roll_joint. nq = nv = 7. -->
<robot name="arm7">
  <link name="base_link">
    <inertial>
      <origin xyz="0.01 -0.005 0.05" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.01006035" ixy="-0.0008479859" ixz="0.000426794" iyy="0.01399011" iyz="-0.0002374153" izz="0.01728287"/>
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="87" velocity="2.2"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0.003 0.02 0.08" rpy="0.05 0 0.1"/>
      <mass value="3.2"/>
      <inertia ixx="0.0124202" ixy="9.790334e-05" ixz="0.0003361037" iyy="0.01176639" iyz="0.0008141691" izz="0.007226744"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0.04 0.16" rpy="0.1 0 -0.05"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.7" upper="1.7" effort="87" velocity="2.2"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0.01 -0.01 0.14" rpy="0 0 0"/>
      <mass value="2.8"/>
      <inertia ixx="0.02313633" ixy="6.493398e-05" ixz="-0.001720001" iyy="0.02269564" iyz="0.002077354" izz="0.004614703"/>
    </inertial>
  </link>
  <joint name="upper_arm_roll_joint" type="continuous">
    <parent link="upper_arm_link"/>
    <child link="elbow_link"/>
    <origin xyz="0.02 0 0.3" rpy="0.2 -0.1 0.05"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" velocity="2.5"/>
  </joint>
  <link name="elbow_link">
    <inertial>
      <origin xyz="-0.015 0.01 0.05" rpy="0 0.2 0"/>
      <mass value="2"/>
      <inertia ixx="0.004332529" ixy="-7.258433e-05" ixz="-0.0001160313" iyy="0.0045124" iyz="-0.0004485969" izz="0.002521737"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="elbow_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 0.03 0.1" rpy="0 0.25 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="0.1" effort="40" velocity="2.6"/>
    <dynamics damping="0.2" friction="0.05"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="0 0.008 0.12" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.009650281" ixy="-4.853049e-05" ixz="0.0003665569" iyy="0.009522934" iyz="0.001085628" izz="0.001466785"/>
    </inertial>
  </link>
  <joint name="forearm_slide_joint" type="prismatic">
    <parent link="forearm_link"/>
    <child link="slider_link"/>
    <origin xyz="0 0 0.22" rpy="-0.15 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="0.12" effort="120" velocity="0.4"/>
    <dynamics damping="2" friction="1"/>
  </joint>
  <link name="slider_link">
    <inertial>
      <origin xyz="0.005 0 0.04" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.001328845" ixy="3.608793e-05" ixz="-0.0001217109" iyy="0.001256024" iyz="9.991503e-06" izz="0.0008067976"/>
    </inertial>
  </link>
  <joint name="wrist_pitch_joint" type="revolute">
    <parent link="slider_link"/>
    <child link="wrist_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="3.7" effort="12" velocity="3"/>
  </joint>
  <link name="wrist_link">
    <inertial>
      <origin xyz="0.01 0.005 0.03" rpy="0.1 0.1 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000661927" ixy="-9.309759e-06" ixz="2.78495e-05" iyy="0.0006483801" iyz="5.470307e-05" izz="0.0005030262"/>
    </inertial>
  </link>
  <joint name="wrist_roll_joint" type="revolute">
    <parent link="wrist_link"/>
    <child link="flange_link"/>
    <origin xyz="0.03 0 0.07" rpy="0.05 -0.3 0.2"/>
    <axis xyz="0.267261 0.534522 0.801784"/>
    <limit lower="-2.9" upper="2.9" effort="12" velocity="3"/>
  </joint>
  <link name="flange_link">
    <inertial>
      <origin xyz="0 0.002 0.015" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.0001318207" ixy="-3.648332e-06" ixz="1.507519e-05" iyy="0.0001305806" iyz="-1.272937e-05" izz="0.0001800987"/>
    </inertial>
  </link>
  <joint name="tool_fixed_joint" type="fixed">
    <parent link="flange_link"/>
    <child link="tool_link"/>
    <origin xyz="0 0 0.03" rpy="0 0.1 -0.785398"/>
  </joint>
  <link name="tool_link">
    <inertial>
      <origin xyz="0 0.01 0.05" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0003360494" ixy="-8.926e-06" ixz="2.654389e-05" iyy="0.0003595949" iyz="2.993386e-05" izz="0.0001268557"/>
    </inertial>
  </link>
</robot>
