# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo top-mug_1
name: top-mug_1
hand: dlr_hit_2
grasp_type: top
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  ring, thumb)'
grip_fingers: [thumb, index, middle, ring]
object_motion: [0.0002, 0.251]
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
  joints: {thumb_j0: -0.009586, thumb_j1: -2.0e-06, thumb_j2: 0.004766, index_j0: -0.000117, index_j1: 0.10357,
    index_j2: 0.006313, middle_j0: 0.000203, middle_j1: 0.105046, middle_j2: 0.006873, ring_j0: 0.000638, ring_j1: 0.192681,
    ring_j2: 0.094384, little_j0: -0.0, little_j1: 1.160661, little_j2: 1.06066}
  X_WO:
    xyz: [0.09983, -0.02066, -0.000366]
    rpy_deg: [0.083, 0.2677, 89.9917]
