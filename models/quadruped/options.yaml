# Generator options for the test quadruped (free-flyer, point feet).
robot: quadruped
base: free_flyer
frames: [base_link, imu_link, lf_foot, rf_foot, lh_foot, rh_foot]
contacts:
  - {name: lf, frame: lf_foot, type: 3d}
  - {name: rf, frame: rf_foot, type: 3d}
  - {name: lh, frame: lh_foot, type: 3d}
  - {name: rh, frame: rh_foot, type: 3d}
contact_sets:
  - {name: four_feet, contacts: [lf, rf, lh, rh]}
  - {name: trot_lf_rh, contacts: [lf, rh]}
