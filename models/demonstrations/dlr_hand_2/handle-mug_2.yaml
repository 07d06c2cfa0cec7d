# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo handle-mug_2
name: handle-mug_2
hand: dlr_hand_2
grasp_type: handle
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  thumb)'
grip_fingers: [thumb, index, middle]
object_motion: [0.0003, 0.2539]
object:
  id: mug_2
  rest_pose: 0
  xy: [0.1, -0.12]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [0.2243, 0.005, 0.085]
    rpy_deg: [-90.0, -0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0, ring_j1: 1.2, ring_j2: 1.2}
  grip_fingers: [thumb, index, middle]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.095, 0.1643, 0.085]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 1.2, ring_j2: 1.2}
- label: h_g
  X_WH:
    xyz: [0.095, 0.1043, 0.085]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: -0.000141, thumb_j1: 0.41109, thumb_j2: 0.412317, index_j0: 0.0, index_j1: 0.108902, index_j2: 0.011558,
    middle_j0: 0.004001, middle_j1: 0.427237, middle_j2: 0.332065, ring_j0: 0.0, ring_j1: 1.2, ring_j2: 1.2}
  X_WO:
    xyz: [0.100031, -0.136874, 0.00033]
    rpy_deg: [-0.0058, 0.3028, 89.9874]
