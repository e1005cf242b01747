# Test bench: two TALOS joints on one classic CAN bus (1 Mbit/s), for the socket-level test over
# two emulated SJA1000 controllers in QEMU (fb_guest_tests --kvaser). Not a robot configuration.
partial: true
rate_hz: 1000
heartbeat_hz: 100
buses:
  - name: bench_classic
    interface: can0
    mode: classic
    nominal_bitrate: 1000000
    joints:
      leg_left_4_joint: {node: 1}
      arm_left_1_joint: {node: 2}
