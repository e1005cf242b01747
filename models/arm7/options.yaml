# Generator options for the 7-DoF test arm (fixed base, prismatic and continuous joints).
robot: arm7
base: fixed
frames:
  - tool_link
  - forearm_link
  - {name: tool_tip, parent: tool_link, translation: [0.03, -0.02, 0.08]}  # a point frame off the link's axes
contacts:
  - {name: tool_point, frame: tool_tip, type: 3d}
  - {name: tool_surface, frame: tool_link, type: 6d}
contact_sets:
  - {name: tool_point_3d, contacts: [tool_point]}
  - {name: tool_surface_6d, contacts: [tool_surface]}
