# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo handle-mug_1
name: handle-mug_1
hand: dlr_hand_2
grasp_type: handle
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, thumb)'
grip_fingers: [thumb, index, middle]
object_motion: []
object:
  id: mug_1
  rest_pose: 0
  xy: [0.1, -0.12]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [0.240765, 0.03, 0.095]
    rpy_deg: [-90.0, -0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0, ring_j1: 1.2, ring_j2: 1.2}
  grip_fingers: [thumb, index, middle]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.07, 0.180765, 0.095]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 1.2, ring_j2: 1.2}
- label: h_g
  X_WH:
    xyz: [0.07, 0.120765, 0.095]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.046205, thumb_j1: 0.142847, thumb_j2: 0.420005, index_j0: 0.213927, index_j1: 0.235215, index_j2: 0.651474,
    middle_j0: 0.221738, middle_j1: 0.321374, middle_j2: 0.729032, ring_j0: 1.8e-05, ring_j1: 1.199906, ring_j2: 1.200004}
  X_WO:
    xyz: [0.03256, -0.134844, 0.056272]
    rpy_deg: [-18.7636, 26.1427, 90.0222]
