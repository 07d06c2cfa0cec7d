# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch_support-tablet_tube
name: pinch_support-tablet_tube
hand: dlr_hit_2
grasp_type: pinch_support
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  thumb)'
grip_fingers: [thumb, index, middle]
object_motion: [0.0006, 1.5801]
object:
  id: tablet_tube
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.027, 0.02, 0.232]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.073, 0.02, 0.292]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.073, 0.02, 0.232]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: -0.000975, thumb_j1: 0.457229, thumb_j2: 0.45873, index_j0: -0.000692, index_j1: 0.116351,
    index_j2: 0.018221, middle_j0: 0.000577, middle_j1: 0.100537, middle_j2: 0.002568, ring_j0: 0.0, ring_j1: 0.1,
    ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
  X_WO:
    xyz: [0.100498, -0.000207, 0.000244]
    rpy_deg: [-0.301, -0.9092, 1.2611]
