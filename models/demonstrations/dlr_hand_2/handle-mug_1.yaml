# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo handle-mug_1
name: handle-mug_1
hand: dlr_hand_2
grasp_type: handle
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  thumb)'
grip_fingers: [thumb, index, middle]
object_motion: [0.0003, 0.2691]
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
  joints: {thumb_j0: -9.0e-05, thumb_j1: 0.405846, thumb_j2: 0.406957, index_j0: -0.000213, index_j1: 0.157798,
    index_j2: 0.060424, middle_j0: 0.002231, middle_j1: 0.177207, middle_j2: 0.079813, ring_j0: 0.0, ring_j1: 1.2,
    ring_j2: 1.2}
  X_WO:
    xyz: [0.099872, -0.139674, 0.00015]
    rpy_deg: [-0.0081, 0.2708, 89.9449]
