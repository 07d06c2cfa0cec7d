# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch_support-coke_bottle
name: pinch_support-coke_bottle
hand: dlr_hit_2
grasp_type: pinch_support
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  thumb)'
grip_fingers: [thumb, index, middle]
object_motion: [0.0, 0.0795]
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
  joints: {thumb_j0: 5.0e-06, thumb_j1: 0.192823, thumb_j2: 0.193569, index_j0: -0.000104, index_j1: 0.11372, index_j2: 0.014641,
    middle_j0: 0.00016, middle_j1: 0.11714, middle_j2: 0.018094, ring_j0: -0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: -0.0,
    little_j1: 0.1, little_j2: 0.0}
  X_WO:
    xyz: [0.099811, -2.0e-06, 3.9e-05]
    rpy_deg: [0.0228, -0.0085, 0.005]
