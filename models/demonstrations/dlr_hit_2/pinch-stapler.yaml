# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch-stapler
name: pinch-stapler
hand: dlr_hit_2
grasp_type: pinch
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, thumb)'
grip_fingers: [thumb, index, middle]
object_motion: []
object:
  id: stapler
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [-0.055, 0.022, 0.14]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.078, -0.055, 0.2]
    rpy_deg: [180.0, -0.0, 90.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.15, thumb_j2: 0.15, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.078, -0.055, 0.14]
    rpy_deg: [180.0, -0.0, 90.0]
  joints: {thumb_j0: -0.159427, thumb_j1: 0.315469, thumb_j2: 0.596427, index_j0: -0.261827, index_j1: 0.496973,
    index_j2: 0.762713, middle_j0: 0.261865, middle_j1: 0.048363, middle_j2: 0.763072, ring_j0: 0.261805, ring_j1: -1.0e-06,
    ring_j2: 0.923236, little_j0: 1.7e-05, little_j1: 0.499977, little_j2: 0.799641}
  X_WO:
    xyz: [0.063723, 0.01283, 0.011288]
    rpy_deg: [1.6281, -53.1619, 126.5378]
