# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch-coke_bottle
name: pinch-coke_bottle
hand: dlr_hit_2
grasp_type: pinch
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, ring, thumb)'
grip_fingers: [thumb, index, middle, ring]
object_motion: [0.0, 0.0806]
object:
  id: coke_bottle
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.048, 0.022, 0.29]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.052, 0.022, 0.35]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.15, thumb_j2: 0.15, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.052, 0.022, 0.29]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.000117, thumb_j1: 0.191826, thumb_j2: 0.192641, index_j0: -0.000129, index_j1: 0.115064,
    index_j2: 0.015968, middle_j0: 0.000106, middle_j1: 0.118637, middle_j2: 0.019715, ring_j0: 0.000785, ring_j1: 0.245575,
    ring_j2: 0.146935, little_j0: 0.0, little_j1: 0.406691, little_j2: 0.306424}
  X_WO:
    xyz: [0.100199, 7.9e-05, -8.4e-05]
    rpy_deg: [0.0848, -0.1241, -0.0063]
