# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo power-coke_bottle
name: power-coke_bottle
hand: dlr_hit_2
grasp_type: power
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, thumb)'
grip_fingers: [thumb, index, middle]
object_motion: []
object:
  id: coke_bottle
  rest_pose: 0
  xy: [0.25, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.16, -0.045, 0.11]
    rpy_deg: [90.0, 0.0, 90.0]
  approach_distance: 0.08
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.01, -0.045, 0.11]
    rpy_deg: [90.0, -0.0, 90.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.09, -0.045, 0.11]
    rpy_deg: [90.0, -0.0, 90.0]
  joints: {thumb_j0: 0.261804, thumb_j1: -1.0e-05, thumb_j2: 0.248489, index_j0: 0.261801, index_j1: 0.275321, index_j2: 0.618317,
    middle_j0: 0.216924, middle_j1: 0.485265, middle_j2: 0.652269, ring_j0: 0.090587, ring_j1: 0.520332, ring_j2: 0.798172,
    little_j0: 1.0e-06, little_j1: 0.600116, little_j2: 0.799712}
  X_WO:
    xyz: [0.177227, 0.104333, 0.061727]
    rpy_deg: [51.9728, -11.7755, 55.017]
