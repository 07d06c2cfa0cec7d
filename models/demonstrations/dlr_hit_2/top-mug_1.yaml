# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo top-mug_1
name: top-mug_1
hand: dlr_hit_2
grasp_type: top
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, ring, thumb)'
grip_fingers: [thumb, index, middle, ring]
object_motion: [0.0002, 0.2745]
object:
  id: mug_1
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [-0.0415, -0.054, 0.235]
    rpy_deg: [180.0, 0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.154, -0.0415, 0.295]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.154, -0.0415, 0.235]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: -0.011112, thumb_j1: -2.0e-06, thumb_j2: 0.009081, index_j0: -0.000319, index_j1: 0.104941,
    index_j2: 0.007032, middle_j0: 0.000106, middle_j1: 0.106377, middle_j2: 0.007943, ring_j0: 0.000271, ring_j1: 0.193721,
    ring_j2: 0.095039, little_j0: -0.0, little_j1: 0.406691, little_j2: 0.306424}
  X_WO:
    xyz: [0.099622, -0.020669, -0.000665]
    rpy_deg: [0.1004, 0.2916, 89.9977]
