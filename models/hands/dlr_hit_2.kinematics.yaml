# DLR-HIT II: the numbers from which pipeline/modelgen.py writes sdf/dlr_hit_2.sdf.
# Source: shared/reference/robots.md (DLR datasheet, Golem controller config, hithand.xacro).
# Metres, kilograms, radians; angles given in degrees are marked _deg.
# Regenerate with: python -m pipeline.modelgen
name: dlr_hit_2
palm:
  mass: 0.55
  # Collision and visual boxes of the palm body, in the hand-base frame H
  # (origin at the wrist adapter's face, z towards the fingers, x out of the palm).
  boxes:
    - {name: palm, center: [-0.004, -0.005, 0.0475], size: [0.052, 0.112, 0.095]}
    - {name: thumb_mount, center: [0.040, 0.040, 0.066], size: [0.040, 0.032, 0.034]}
  # Wrist adapter and force-torque sensor between the arm flange and H (a cylinder below z = 0).
  adapter_length: 0.0783
  adapter_radius: 0.040
finger:
  # Phalanx lengths J1->J2, J2->J3, J3->tip.
  lengths: [0.055, 0.025, 0.025]
  masses: [0.0444, 0.0271, 0.0182]
  # Capsule radii of the proximal, middle and distal phalanges.
  radii: [0.0095, 0.0090, 0.0085]
  # The link between J0 and J1 (they share an origin): a small housing inside the palm.
  knuckle_mass: 0.010
  # Fingertip reference: 25 mm past J3 and 7 mm towards the palm side.
  tip_offset: [0.025, 0.007]
  # Joint limits, J0 abduction, J1 proximal, J2 = J3 middle and distal.
  limits_deg:
    j0: [-15.0, 15.0]
    j1: [0.0, 85.0]
    j2: [0.0, 65.0]
  # Joint velocity and effort limits of the finger drives.
  velocity_limit: 3.0
  effort_limit: 2.0
  # Viscous damping in the joints, N m s / rad.
  damping: 0.005
# Finger base frames in H: xyz (m) and roll-pitch-yaw (rad, URDF convention).
# J0 turns about the base frame's z; J1 shares its origin, its frame rolled by +pi/2;
# all flexion axes are the J1 frame's z, so positive flexion moves the tip towards +z
# of the base frame, which for every finger points to the palm side (+x of H).
fingers:
  - {name: thumb, xyz: [0.062569, 0.044545, 0.080045], rpy: [0.225810, -1.083656, 0.411355]}
  - {name: index, xyz: [-0.002530, 0.036800, 0.108744], rpy: [3.054326, -1.5707963267948966, 0.0]}
  - {name: middle, xyz: [-0.003700, 0.010000, 0.119044], rpy: [3.141592653589793, -1.5707963267948966, 0.0]}
  - {name: ring, xyz: [-0.002530, -0.016800, 0.114044], rpy: [-3.054326, -1.5707963267948966, 0.0]}
  - {name: little, xyz: [0.000972, -0.043396, 0.095044], rpy: [-2.967060, -1.5707963267948966, 0.0]}
