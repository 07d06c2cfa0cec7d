# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch-coke_bottle
name: pinch-coke_bottle
hand: dlr_hit_2
grasp_type: pinch
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  ring, thumb)'
grip_fingers: [thumb, index, middle, ring]
object_motion: [0.0, 0.0806]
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
  grip_fingers: [thumb, index, middle, ring, little]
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
  joints: {thumb_j0: 0.000107, thumb_j1: 0.192744, thumb_j2: 0.19352, index_j0: -9.8e-05, index_j1: 0.113698, index_j2: 0.014636,
    middle_j0: 6.0e-05, middle_j1: 0.117154, middle_j2: 0.018108, ring_j0: 0.000733, ring_j1: 0.244246, ring_j2: 0.145643,
    little_j0: 0.0, little_j1: 1.160661, little_j2: 1.06066}
  X_WO:
    xyz: [0.099812, -1.0e-05, 3.9e-05]
    rpy_deg: [0.0261, -0.0072, 0.0048]
