# The seed paper's scenario (Motion Planning for Multi-Contact Visual Servoing on Humanoid Robots,
# ../../../../shared/seed/): TALOS starts at half_sitting; it shifts its CoM over the right foot,
# steps the left foot forward, puts the right hand on a table and servos four target points seen
# by the head camera into desired image positions while keeping the three contacts. ~9 s at 10 ms.
#
# World frame W: z up, ground at z = 0, x forward; at half_sitting the soles are at
# x = -0.009 m, y = +/-0.085 m, the right hand tool frame at (0.099, -0.427, 0.808) m and the
# camera (rgbd_rgb_optical_frame) at (0.070, 0.013, 1.605) m looking along +x.
robot:
  srdf: ../../../../shared/models/talos/talos.srdf   # relative to this file
  posture: half_sitting                               # start and regularisation posture
dt: 0.01   # s, node period

# Head camera (the team's defaults): 640 x 480 px, optical frame z forward, x right, y down.
camera: {frame: rgbd_rgb_optical_frame, width: 640, height: 480, fx: 525, fy: 525, cx: 320, cy: 240}

# Table: top at 0.75 m (the seed's Gazebo plane), in front of and right of the robot, its near edge
# 0.35 m ahead of the start position of the soles, its left edge 5 cm right of the robot's middle:
# the top is at the height of the bent robot's thighs, and the stepping left leg stays clear of it.
table: {top_height: 0.75, center: [0.64, -0.45], size: [0.60, 0.80]}

# The right gripper's tip (contact right_hand, frame right_gripper_tip) touches the table 0.41 m
# ahead of the soles and 0.42 m to the right, 6 cm past the near edge: reachable after the step
# with a forward lean, as in the seed's Fig. 4-c. The reach goes up to 12 cm above the top, across
# and down; the gripper points down (its tool z axis up) from the reach on. The right arm's joints
# carry the hand from the torso (weights.arm_touchdown_velocity).
hand_contact:
  contact: right_hand
  point: [0.40, -0.42, 0.75]
  clearance: 0.12
  up_axis: [0, 0, 1]
  arm_joints: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint,
               arm_right_5_joint, arm_right_6_joint, arm_right_7_joint]

# Four corners of a 12 x 16 cm square on the table top, beyond the hand. The desired image
# positions are their projections (fx = fy = 525, cx = 320, cy = 240) from a camera pose a bent
# TALOS can take: optical centre at (0.25, -0.15, 1.40) m, looking forward and pitched 0.75 rad
# down (optical axis (cos 0.75, 0, -sin 0.75)), x axis along -y_W. Depths 0.85 and 0.93 m.
visual_targets:
  points:
    - [0.80, -0.07, 0.75]
    - [0.80, -0.23, 0.75]
    - [0.92, -0.23, 0.75]
    - [0.92, -0.07, 0.75]
  desired_px:
    - [270.3, 302.5]
    - [369.7, 302.5]
    - [365.0, 250.6]
    - [275.0, 250.6]

contacts:
  baumgarte_kp: 0      # contact stabilisation a_c = -kd v_c - kp e (the references are where the
  baumgarte_kd: 20     # contacts start, so kp = 0 and a velocity damping suffice)
  friction_mu: 0.7
  # CoP region of the soles (0.21 x 0.13 m boxes centred on the sole frames), with a margin.
  foot_support: [0.08, 0.05]

# Costs: weight / 2 * ||residual||^2, times dt on the running nodes (a running cost is a time
# integral); the impact and terminal nodes take it once (the terminal's state costs times
# `terminal`).
weights:
  com: 1.0e+4                  # m
  foot: 1.0e+5                 # m, rad: swing-foot SE(3) reference
  foot_impact_velocity: 1.0e+4 # m/s, rad/s: swing foot at rest on the node before landing
  hand: 1.0e+6                 # m: hand reach reference
  hand_hold: 1.0e+2            # m: the hand stays near its start before the reach (the seed's low-weight hand task)
  hand_impact: 1.0e+2          # N s: the hand's touch-down impulse (its approach velocity)
  hand_orientation: 1.0e+4     # unit vector: the gripper points down, from the reach on
  hand_angular_velocity: 1.0e+2  # rad/s: the gripper does not turn on the table nor over the reach's last
                               # 0.3 s (the plan's point contact leaves it free to; the simulator's box
                               # gripper then pivots on a corner and carries the tip 1.4 cm along)
  hand_above_table: 1.0e+8     # m: receding horizon: the tip not below the table top where the reach is
                               # over it (a window planned before the touch-down pressed the hand 5 mm
                               # into the table until the next replan knew of the contact; at 1e7 the
                               # paper run's touch-down peaked at 166 to 194 N for output latencies of
                               # 14 to 28 ms; at 1e8, 90 to 117 N from 10 to 30 ms, and 57 to 107 N with
                               # arm_touchdown_velocity below; docs/journal/sim.md)
  hand_load_ramp: 1.0e-3       # N: offline: the hand's force held down, the weight falling to 0 over
                               # 0.3 s from the touch-down (the plan loaded the hand with 120 N at once)
  hand_contact: 1.0e+6         # m: the contact point stays on the table point while in contact
                               # (within 0.1 mm; at 1e5 it sank 1 mm below the top, and the policy
                               # pressed the gripper that far into the simulator's table)
  arm_touchdown_velocity: 1.0e+1  # rad/s: the right arm's joints near rest over the reach's last 0.3 s and
                               # the first 0.1 s on the table (without it the plan touches down with the
                               # shoulder and the wrist turning at 1.3 rad/s about the resting tip, and the
                               # first policy that knows of the contact lifted the gripper off: x + 10 cm
                               # at 30 ms of output latency peaked at 179 N; docs/journal/sim.md)
  hand_force: 1.0e-3           # N: receding horizon: the hand's force about the plan's, so that the
                               # feedback gains do not pull on or push along a table the hand rests on
  posture_base: 1.0e+1         # base position and orientation towards half_sitting
  posture_legs: 1.0e+0
  posture_torso: 1.0e+0
  posture_arms: 1.0e+1
  posture_head: 1.0e-1
  velocity: 1.0e+0             # generalized velocity
  control: 1.0e-3              # N m
  torque_limits: 1.0e+1        # N m outside 99.5 % of the URDF effort limits (soft; the box of box-FDDP is hard)
  joint_limits: 1.0e+5         # rad outside the URDF limits
  friction: 1.0e+2             # N outside the friction cones
  center_of_pressure: 1.0e-1   # N m of foot moment beyond the CoP region
  yaw_moment: 1.0e-1           # N m of foot yaw moment beyond what friction holds on the CoP region
  visual: 1.0e+0               # px
  terminal: 10                 # multiplier of the state costs on the terminal node
  plan_tracking: 10            # receding horizon: multiplier of the posture weights towards the offline plan

phases:
  # 1: double support, the CoM moves over the right foot and slightly down.
  - {name: com_over_right_foot, duration: 1.2, contacts: feet_2x6d,
     com: {over: right_foot, offset: [0.0, 0.0, -0.02]}}
  # 2: right-foot support, the left foot steps 15 cm forward on an arc of 10 cm apex; impact.
  - {name: left_step, duration: 0.8, contacts: right_foot_6d,
     swing: {contact: left_foot, step: [0.15, 0.0, 0.0], apex: 0.10}, impact_at_end: true}
  # 2b: double support, the CoM moves to the middle of the new support polygon and down.
  - {name: com_to_feet, duration: 1.0, contacts: feet_2x6d,
     com: {over: feet, offset: [0.02, -0.02, -0.05]}}
  # 3: double support, the right hand reaches the table contact point; impact, three contacts.
  - {name: hand_reach, duration: 2.0, contacts: feet_2x6d, hand_reach: true, impact_at_end: true,
     com: {over: feet, offset: [0.05, -0.05, -0.06]}}
  # 4: three contacts, the head camera servos the four points.
  - {name: visual_servo, duration: 4.0, contacts: feet_2x6d_right_hand_3d, visual: true}
