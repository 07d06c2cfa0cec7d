# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo power-dumpling_box
name: power-dumpling_box
hand: dlr_hit_2
grasp_type: power
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, little, middle,
  ring, thumb)'
grip_fingers: [thumb, index, middle, ring, little]
object_motion: [0.0004, 0.0092]
object:
  id: dumpling_box
  rest_pose: 2
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [0.0, -0.045, 0.23]
    rpy_deg: [180.0, 0.0, 90.0]
  approach_distance: 0.08
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.1, -0.045, 0.31]
    rpy_deg: [180.0, -0.0, 90.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.1, -0.045, 0.23]
    rpy_deg: [180.0, -0.0, 90.0]
  joints: {thumb_j0: -0.000116, thumb_j1: 0.135232, thumb_j2: 0.142271, index_j0: 0.000105, index_j1: 0.128812,
    index_j2: 0.029967, middle_j0: 6.1e-05, middle_j1: 0.136044, middle_j2: 0.037044, ring_j0: 6.0e-06, ring_j1: 0.128566,
    ring_j2: 0.029505, little_j0: -3.2e-05, little_j1: 0.106159, little_j2: 0.007205}
  X_WO:
    xyz: [0.099952, -0.025018, 0.050334]
    rpy_deg: [-89.9866, 0.0005, 0.0532]
