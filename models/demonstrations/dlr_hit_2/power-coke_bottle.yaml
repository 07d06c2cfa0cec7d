# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo power-coke_bottle
name: power-coke_bottle
hand: dlr_hit_2
grasp_type: power
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, little,
  middle, ring, thumb)'
grip_fingers: [thumb, index, middle, ring, little]
object_motion: [0.0, 0.0876]
object:
  id: coke_bottle
  rest_pose: 0
  xy: [0.25, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.16, -0.051, 0.11]
    rpy_deg: [90.0, 0.0, 90.0]
  approach_distance: 0.08
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.01, -0.051, 0.11]
    rpy_deg: [90.0, -0.0, 90.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.09, -0.051, 0.11]
    rpy_deg: [90.0, -0.0, 90.0]
  joints: {thumb_j0: -0.000149, thumb_j1: 0.116736, thumb_j2: 0.120735, index_j0: 2.4e-05, index_j1: 0.215965, index_j2: 0.119768,
    middle_j0: -2.4e-05, middle_j1: 0.262766, middle_j2: 0.170684, ring_j0: -3.9e-05, ring_j1: 0.221271, ring_j2: 0.12679,
    little_j0: -1.7e-05, little_j1: 0.119514, little_j2: 0.023206}
  X_WO:
    xyz: [0.249933, -0.000212, -0.000152]
    rpy_deg: [0.0322, -0.0759, -0.0545]
