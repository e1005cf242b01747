# TALOS joint buses: 32 revolute joints of talos_reduced.urdf on five CAN FD buses
# (1 Mbit/s arbitration, 5 Mbit/s data phase). Each bus carries its joints' setpoints in one
# 64-byte group frame per cycle (node IDs 1..7 = group 0) and one 8-byte feedback frame per joint.
# Joint limits are read from the URDF; only the bus mapping and the gain ceilings live here.
# `build/bin/can_budget firmware_bridge/config/talos_can.yaml` prints the load of every bus.
rate_hz: 1000
heartbeat_hz: 100
max_bus_load: 0.70
timing:
  plan_max_age_ms: 50            # host: plan older than this -> safe mode
  feedback_timeout_ms: 5         # host: joint silent this long -> safe mode
  device_heartbeat_timeout_ms: 20  # driver: host silent this long -> damping
  estop_repeats: 3
safety:
  mode: damping                  # damping | hold (last measured position, low gains)
  damping_kd: 2.0
  hold_kp: 20.0
  hold_kd: 2.0
gains:
  kp_max: 1000.0
  kd_max: 50.0
encoding:
  position_margin_rad: 0.1
  over_range: 1.25
buses:
  - name: torso_head_grippers
    interface: can0
    mode: fd
    nominal_bitrate: 1000000
    data_bitrate: 5000000
    joints:
      torso_1_joint: {node: 1}
      torso_2_joint: {node: 2}
      head_1_joint: {node: 3, kp_max: 200.0, kd_max: 10.0}
      head_2_joint: {node: 4, kp_max: 200.0, kd_max: 10.0}
      gripper_left_joint: {node: 5, kp_max: 100.0, kd_max: 5.0}
      gripper_right_joint: {node: 6, kp_max: 100.0, kd_max: 5.0}
  - name: arm_left
    interface: can1
    mode: fd
    nominal_bitrate: 1000000
    data_bitrate: 5000000
    joints:
      arm_left_1_joint: {node: 1}
      arm_left_2_joint: {node: 2}
      arm_left_3_joint: {node: 3}
      arm_left_4_joint: {node: 4}
      arm_left_5_joint: {node: 5, kp_max: 300.0, kd_max: 20.0}
      arm_left_6_joint: {node: 6, kp_max: 300.0, kd_max: 20.0}
      arm_left_7_joint: {node: 7, kp_max: 300.0, kd_max: 20.0}
  - name: arm_right
    interface: can2
    mode: fd
    nominal_bitrate: 1000000
    data_bitrate: 5000000
    joints:
      arm_right_1_joint: {node: 1}
      arm_right_2_joint: {node: 2}
      arm_right_3_joint: {node: 3}
      arm_right_4_joint: {node: 4}
      arm_right_5_joint: {node: 5, kp_max: 300.0, kd_max: 20.0}
      arm_right_6_joint: {node: 6, kp_max: 300.0, kd_max: 20.0}
      arm_right_7_joint: {node: 7, kp_max: 300.0, kd_max: 20.0}
  - name: leg_left
    interface: can3
    mode: fd
    nominal_bitrate: 1000000
    data_bitrate: 5000000
    joints:
      leg_left_1_joint: {node: 1}
      leg_left_2_joint: {node: 2}
      leg_left_3_joint: {node: 3}
      leg_left_4_joint: {node: 4}
      leg_left_5_joint: {node: 5}
      leg_left_6_joint: {node: 6}
  - name: leg_right
    interface: can4
    mode: fd
    nominal_bitrate: 1000000
    data_bitrate: 5000000
    joints:
      leg_right_1_joint: {node: 1}
      leg_right_2_joint: {node: 2}
      leg_right_3_joint: {node: 3}
      leg_right_4_joint: {node: 4}
      leg_right_5_joint: {node: 5}
      leg_right_6_joint: {node: 6}
