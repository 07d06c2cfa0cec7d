# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch-coke_bottle
name: pinch-coke_bottle
hand: dlr_hit_2
grasp_type: pinch
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, ring, thumb)'
grip_fingers: [thumb, index, middle, ring]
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
  joints: {thumb_j0: -0.129666, thumb_j1: -6.0e-06, thumb_j2: 0.425726, index_j0: 0.045768, index_j1: 0.02919, index_j2: 0.452418,
    middle_j0: 0.137711, middle_j1: 0.106382, middle_j2: 0.502327, ring_j0: 0.103189, ring_j1: 0.371867, ring_j2: 0.690084,
    little_j0: 3.0e-06, little_j1: 0.500114, little_j2: 0.799703}
  X_WO:
    xyz: [0.110506, -0.007878, 0.00723]
    rpy_deg: [-4.0637, 0.2181, -11.2291]
