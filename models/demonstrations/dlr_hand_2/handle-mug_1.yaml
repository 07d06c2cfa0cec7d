# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo handle-mug_1
name: handle-mug_1
hand: dlr_hand_2
grasp_type: handle
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, thumb)'
object:
  id: mug_1
  rest_pose: 0
  xy: [0.1, -0.12]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [0.250765, 0.03, 0.09]
    rpy_deg: [-90.0, -0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0, ring_j1: 1.2, ring_j2: 1.2}
  closed: {thumb_j1: 1.0, thumb_j2: 0.8, index_j1: 0.7, index_j2: 0.9, middle_j1: 0.7, middle_j2: 0.9}
approach:
- label: h_t
  X_WH:
    xyz: [0.07, 0.190765, 0.09]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 1.2, ring_j2: 1.2}
- label: h_g
  X_WH:
    xyz: [0.07, 0.130765, 0.09]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.061014, thumb_j1: 0.607712, thumb_j2: 0.672341, index_j0: 0.087928, index_j1: 0.372003, index_j2: 0.868238,
    middle_j0: -8.0e-06, middle_j1: 0.700484, middle_j2: 0.899682, ring_j0: -2.0e-06, ring_j1: 1.199982, ring_j2: 1.199994}
  X_WO:
    xyz: [0.05035, -0.152879, 0.030565]
    rpy_deg: [-49.4819, -4.5021, 45.0466]
