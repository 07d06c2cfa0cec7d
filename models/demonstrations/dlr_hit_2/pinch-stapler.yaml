# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch-stapler
name: pinch-stapler
hand: dlr_hit_2
grasp_type: pinch
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, little,
  middle, ring, thumb)'
grip_fingers: [thumb, index, middle, ring, little]
object_motion: [0.0006, 0.0331]
object:
  id: stapler
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [-0.022, -0.037, 0.225]
    rpy_deg: [180.0, 0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.137, -0.022, 0.285]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.15, thumb_j2: 0.15, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.137, -0.022, 0.225]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: -0.000108, thumb_j1: 0.363388, thumb_j2: 0.36412, index_j0: 0.0, index_j1: 0.108658, index_j2: 0.009835,
    middle_j0: -2.1e-05, middle_j1: 0.115119, middle_j2: 0.015991, ring_j0: 0.0, ring_j1: 0.107558, ring_j2: 0.008501,
    little_j0: -5.4e-05, little_j1: 0.111953, little_j2: 0.012938}
  X_WO:
    xyz: [0.100207, -0.00015, 0.000679]
    rpy_deg: [-0.0573, -0.0198, 90.0057]
