# Generator options for TALOS (talos_reduced.urdf by default; the build's TALOS_URDF overrides).
robot: talos
base: free_flyer
locked_joints: {}
# Operational frames: the soles, the tool frames at both wrists, the head camera, the base and torso,
# and the right gripper's tip: the lowest point of its closed fingertips when it points down
# (fingertip boxes end 0.180 m below the tool frame along its z axis; 2 mm more for a gripper
# tilted by a degree or two), where it touches the table.
frames:
  - left_sole_link
  - right_sole_link
  - wrist_left_ft_tool_link
  - wrist_right_ft_tool_link
  - rgbd_rgb_optical_frame
  - base_link
  - torso_2_link
  # The lowest point of the fingertips' collision boxes (../shared/models/talos/collision_boxes.yaml)
  # with the gripper closed: where the simulator's gripper touches the table.
  - {name: right_gripper_tip, parent: wrist_right_ft_tool_link, translation: [0, 0, -0.1803]}
contacts:
  - {name: left_foot, frame: left_sole_link, type: 6d}
  - {name: right_foot, frame: right_sole_link, type: 6d}
  - {name: right_hand, frame: right_gripper_tip, type: 3d}
# The contact phases of the paper's motion: double support, single support on either foot,
# and both feet plus the right hand on the table.
contact_sets:
  - {name: feet_2x6d, contacts: [left_foot, right_foot]}
  - {name: right_foot_6d, contacts: [right_foot]}
  - {name: left_foot_6d, contacts: [left_foot]}
  - {name: feet_2x6d_right_hand_3d, contacts: [left_foot, right_foot, right_hand]}
