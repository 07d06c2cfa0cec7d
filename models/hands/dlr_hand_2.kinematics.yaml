# DLR Hand II (the 4-finger hand on DLR Justin): the numbers from which pipeline/modelgen.py writes
# sdf/dlr_hand_2.sdf. Source: shared/reference/robots.md (the authors' framework's controller and
# simulation configs). Metres, kilograms, radians; angles given in degrees are marked _deg.
# Regenerate with: python -m pipeline.modelgen
name: dlr_hand_2
palm:
  # Not in the reference: masses and the palm's shape are estimates. The palm lies behind the
  # finger roots (x < -0.03 of H, where the fingers' bases are) with a thumb column in front.
  mass: 0.9
  boxes:
    - {name: palm, center: [-0.052, -0.012, 0.0575], size: [0.044, 0.12, 0.115]}
    - {name: thumb_mount, center: [0.012, 0.046, 0.075], size: [0.084, 0.036, 0.036]}
  adapter_length: 0.1041
  adapter_radius: 0.045
finger:
  # Phalanx lengths J1->J2, J2->J3, and the fingertip reference 29 mm past J3.
  lengths: [0.075, 0.040, 0.029]
  masses: [0.09, 0.05, 0.03]
  radii: [0.0115, 0.0105, 0.0095]
  knuckle_mass: 0.02
  tip_offset: [0.029, 0.006]
  limits_deg:
    j0: [-30.0, 30.0]
    j1: [-20.0, 86.0]
    j2: [-10.0, 105.0]
  velocity_limit: 3.0
  effort_limit: 4.0
  damping: 0.01
# Finger base frames in H: xyz (m) and roll-pitch-yaw (rad, URDF convention), the rotations being
# robots.md's matrices (x along the finger, z to the palm side, as the DLR-HIT II's).
fingers:
  - {name: thumb, xyz: [0.050336, 0.046195, 0.093904], rpy: [0.179937, -0.991728, 0.051809]}
  - {name: index, xyz: [-0.048221, 0.023579, 0.131844], rpy: [-0.387491, -1.338031, -2.619961]}
  - {name: middle, xyz: [-0.046913, -0.016252, 0.126300], rpy: [-0.387491, -1.338031, -2.619961]}
  - {name: ring, xyz: [-0.037441, -0.062333, 0.120810], rpy: [-0.387491, -1.338031, -2.619961]}
