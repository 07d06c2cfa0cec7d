# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo handle-mug_1
name: handle-mug_1
hand: dlr_hand_2
grasp_type: handle
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  thumb)'
grip_fingers: [thumb, index, middle]
object_motion: [0.0003, 0.2689]
object:
  id: mug_1
  rest_pose: 0
  xy: [0.1, -0.12]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [0.2258, 0.0, 0.08]
    rpy_deg: [-90.0, -0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0, ring_j1: 1.2, ring_j2: 1.2}
  grip_fingers: [thumb, index, middle]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.1, 0.1658, 0.08]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 1.2, ring_j2: 1.2}
- label: h_g
  X_WH:
    xyz: [0.1, 0.1058, 0.08]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: -0.000143, thumb_j1: 0.408028, thumb_j2: 0.409351, index_j0: -0.00015, index_j1: 0.155749,
    index_j2: 0.058327, middle_j0: 0.002098, middle_j1: 0.173328, middle_j2: 0.075957, ring_j0: 0.0, ring_j1: 1.2,
    ring_j2: 1.2}
  X_WO:
    xyz: [0.100148, -0.139885, 0.000458]
    rpy_deg: [0.0232, 0.2957, 90.0467]
