# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo top-mug_1
name: top-mug_1
hand: dlr_hand_2
grasp_type: top
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  thumb)'
grip_fingers: [thumb, index, middle]
object_motion: [0.0003, 0.2667]
object:
  id: mug_1
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [-0.0415, -0.03, 0.276]
    rpy_deg: [180.0, 0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.13, -0.0415, 0.336]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.13, -0.0415, 0.276]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: 8.4e-05, thumb_j1: 0.241294, thumb_j2: 0.241683, index_j0: -5.3e-05, index_j1: 0.306367, index_j2: 0.207112,
    middle_j0: 0.000535, middle_j1: 0.414092, middle_j2: 0.315365, ring_j0: 0.0, ring_j1: 1.16066, ring_j2: 1.06066}
  X_WO:
    xyz: [0.099738, -0.020042, 0.000363]
    rpy_deg: [0.0339, 0.3123, 89.9932]
