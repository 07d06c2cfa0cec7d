# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch_support-coke_bottle
name: pinch_support-coke_bottle
hand: dlr_hit_2
grasp_type: pinch_support
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, thumb)'
grip_fingers: [thumb, index, middle]
object_motion: []
object:
  id: coke_bottle
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.048, 0.022, 0.29]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {}
  grip_fingers: [thumb, index, middle]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.052, 0.022, 0.35]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.15, thumb_j2: 0.15, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.052, 0.022, 0.29]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: -0.231358, thumb_j1: -0.0, thumb_j2: 0.56025, index_j0: -0.03648, index_j1: 0.068301, index_j2: 0.461859,
    middle_j0: 0.110185, middle_j1: 0.107718, middle_j2: 0.466965, ring_j0: -1.6e-05, ring_j1: 0.100016, ring_j2: 7.0e-06,
    little_j0: -1.5e-05, little_j1: 0.100018, little_j2: 7.0e-06}
  X_WO:
    xyz: [0.133514, -0.004855, 0.010539]
    rpy_deg: [-4.3727, -11.9118, 1.4233]
