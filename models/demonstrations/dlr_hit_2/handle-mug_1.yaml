# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo handle-mug_1
name: handle-mug_1
hand: dlr_hit_2
grasp_type: handle
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, thumb)'
grip_fingers: [thumb, index]
object_motion: [0.0003, 0.2535]
object:
  id: mug_1
  rest_pose: 0
  xy: [0.3, 0.0]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [0.0726, 0.1437, 0.0625]
    rpy_deg: [45.0, -90.0, 45.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0, index_j1: 0.0, middle_j1: 1.4, middle_j2: 1.1, ring_j1: 1.4, ring_j2: 1.1,
    little_j1: 1.4, little_j2: 1.1}
  grip_fingers: [thumb, index]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.0963, 0.0726, 0.0625]
    rpy_deg: [90.0, -90.0, 90.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.0, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 1.4, middle_j2: 1.1, ring_j0: 0.0, ring_j1: 1.4, ring_j2: 1.1, little_j0: 0.0, little_j1: 1.4, little_j2: 1.1}
- label: h_g
  X_WH:
    xyz: [0.1563, 0.0726, 0.0625]
    rpy_deg: [90.0, -90.0, 90.0]
  joints: {thumb_j0: 5.3e-05, thumb_j1: 0.754148, thumb_j2: 0.754322, index_j0: -0.00028, index_j1: 0.055356, index_j2: 0.062882,
    middle_j0: -5.7e-05, middle_j1: 1.400389, middle_j2: 1.1, ring_j0: 0.0, ring_j1: 1.4, ring_j2: 1.1, little_j0: 0.0,
    little_j1: 1.4, little_j2: 1.1}
  X_WO:
    xyz: [0.30011, -0.01973, 0.000242]
    rpy_deg: [0.0015, 0.275, 90.0656]
