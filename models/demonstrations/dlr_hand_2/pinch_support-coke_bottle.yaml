# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch_support-coke_bottle
name: pinch_support-coke_bottle
hand: dlr_hand_2
grasp_type: pinch_support
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  thumb)'
grip_fingers: [thumb, index, middle]
object_motion: [0.0, 0.0834]
object:
  id: coke_bottle
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.045, 0.02, 0.35]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {}
  grip_fingers: [thumb, index, middle]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.055, 0.02, 0.41]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.1, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.055, 0.02, 0.35]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.000373, thumb_j1: 0.255564, thumb_j2: 0.156753, index_j0: 1.0e-05, index_j1: 0.422431, index_j2: 0.32308,
    middle_j0: 0.00075, middle_j1: 0.536248, middle_j2: 0.437803, ring_j0: 0.0, ring_j1: 0.1, ring_j2: -0.0}
  X_WO:
    xyz: [0.100146, 7.8e-05, -0.000115]
    rpy_deg: [0.0555, -0.0778, -0.0599]
