# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo power-coke_bottle
name: power-coke_bottle
hand: dlr_hit_2
grasp_type: power
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, little,
  middle, ring, thumb)'
grip_fingers: [thumb, index, middle, ring, little]
object_motion: [0.0002, 0.5155]
object:
  id: coke_bottle
  rest_pose: 0
  xy: [0.25, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.16, -0.051, 0.11]
    rpy_deg: [90.0, 0.0, 90.0]
  approach_distance: 0.08
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.01, -0.051, 0.11]
    rpy_deg: [90.0, -0.0, 90.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.09, -0.051, 0.11]
    rpy_deg: [90.0, -0.0, 90.0]
  joints: {thumb_j0: -8.3e-05, thumb_j1: 0.118045, thumb_j2: 0.121639, index_j0: 3.9e-05, index_j1: 0.214362, index_j2: 0.118779,
    middle_j0: -3.7e-05, middle_j1: 0.261109, middle_j2: 0.168975, ring_j0: -5.4e-05, ring_j1: 0.219667, ring_j2: 0.124152,
    little_j0: 4.0e-06, little_j1: 0.118385, little_j2: 0.021931}
  X_WO:
    xyz: [0.250111, -0.000275, -0.000158]
    rpy_deg: [0.0293, -0.0797, 0.4541]
