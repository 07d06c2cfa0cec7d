# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo handle-mug_2
name: handle-mug_2
hand: dlr_hand_2
grasp_type: handle
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, thumb)'
grip_fingers: [thumb, index, middle]
object_motion: []
object:
  id: mug_2
  rest_pose: 0
  xy: [0.1, -0.12]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [0.239251, 0.02, 0.085]
    rpy_deg: [-90.0, -0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0, ring_j1: 1.2, ring_j2: 1.2}
  grip_fingers: [thumb, index, middle]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.08, 0.179251, 0.085]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 1.2, ring_j2: 1.2}
- label: h_g
  X_WH:
    xyz: [0.08, 0.119251, 0.085]
    rpy_deg: [-90.0, -0.0, 180.0]
  joints: {thumb_j0: 0.018526, thumb_j1: 0.141182, thumb_j2: 0.396208, index_j0: 0.129779, index_j1: 0.179842, index_j2: 0.557397,
    middle_j0: 0.183916, middle_j1: 0.415538, middle_j2: 0.836705, ring_j0: 1.7e-05, ring_j1: 1.199908, ring_j2: 1.200004}
  X_WO:
    xyz: [0.05205, -0.129889, 0.009753]
    rpy_deg: [-9.6957, 6.997, 88.0031]
