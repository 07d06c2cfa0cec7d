# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo rim-mug_2
name: rim-mug_2
hand: dlr_hit_2
grasp_type: rim
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  ring, thumb)'
grip_fingers: [thumb, index, middle, ring]
object_motion: [0.0003, 0.2515]
object:
  id: mug_2
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.0735, 0.022, 0.226]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.6, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.0265, 0.022, 0.286]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.6, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.0265, 0.022, 0.226]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: -1.0e-05, thumb_j1: 0.843877, thumb_j2: 0.244723, index_j0: -0.000127, index_j1: 0.104623,
    index_j2: 0.005765, middle_j0: 5.4e-05, middle_j1: 0.109208, middle_j2: 0.010277, ring_j0: 0.000329, ring_j1: 0.197495,
    ring_j2: 0.098877, little_j0: -0.0, little_j1: 1.160661, little_j2: 1.06066}
  X_WO:
    xyz: [0.083206, -0.000241, 0.000413]
    rpy_deg: [-0.0445, 0.255, 0.0375]
