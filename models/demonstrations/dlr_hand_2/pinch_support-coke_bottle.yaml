# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch_support-coke_bottle
name: pinch_support-coke_bottle
hand: dlr_hand_2
grasp_type: pinch_support
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, thumb)'
grip_fingers: [thumb, index, middle]
object_motion: []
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
  joints: {thumb_j0: 0.253216, thumb_j1: 0.543473, thumb_j2: 0.438246, index_j0: 0.189082, index_j1: 0.103733, index_j2: 0.518451,
    middle_j0: 0.078964, middle_j1: 0.46271, middle_j2: 0.793614, ring_j0: 4.3e-05, ring_j1: 0.099985, ring_j2: -3.0e-06}
  X_WO:
    xyz: [0.086597, -0.01096, 0.02003]
    rpy_deg: [9.112, -14.7826, -50.6477]
