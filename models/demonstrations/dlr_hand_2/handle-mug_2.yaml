# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo handle-mug_2
name: handle-mug_2
hand: dlr_hand_2
grasp_type: handle
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, thumb)'
object:
  id: mug_2
  rest_pose: 0
  xy: [0.1, -0.12]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [0.249251, 0.04, 0.09]
    rpy_deg: [-90.0, -0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0, ring_j1: 1.2, ring_j2: 1.2}
  closed: {thumb_j1: 1.0, thumb_j2: 0.8, index_j1: 0.7, index_j2: 0.9, middle_j1: 0.7, middle_j2: 0.9}
approach:
- label: h_t
  X_WH:
    xyz: [0.06, 0.189251, 0.09]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 1.2, ring_j2: 1.2}
- label: h_g
  X_WH:
    xyz: [0.06, 0.129251, 0.09]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.054347, thumb_j1: 0.414865, thumb_j2: 0.575674, index_j0: 0.126901, index_j1: 0.397232, index_j2: 0.724737,
    middle_j0: 0.044835, middle_j1: 0.556685, middle_j2: 0.967487, ring_j0: -3.9e-05, ring_j1: 1.200148, ring_j2: 1.200039}
  X_WO:
    xyz: [-0.004817, -0.128049, 0.083865]
    rpy_deg: [-77.7545, 23.1867, 22.1251]
