# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo rim-water_glass
name: rim-water_glass
hand: dlr_hit_2
grasp_type: rim
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, thumb)'
grip_fingers: [thumb, index]
object_motion: [0.0001, 0.0024]
object:
  id: water_glass
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.103, 0.04, 0.245]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, index_j1: 0.38, index_j2: 0.7, middle_j1: 0.38, middle_j2: 0.7, ring_j1: 0.38, ring_j2: 0.7,
    little_j1: 0.38, little_j2: 0.7, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [-0.003, 0.04, 0.305]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.38, index_j2: 0.7, middle_j0: 0.0,
    middle_j1: 0.38, middle_j2: 0.7, ring_j0: 0.0, ring_j1: 0.38, ring_j2: 0.7, little_j0: 0.0, little_j1: 0.38,
    little_j2: 0.7}
- label: h_g
  X_WH:
    xyz: [-0.003, 0.04, 0.245]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.000211, thumb_j1: 0.097238, thumb_j2: 0.104489, index_j0: 2.8e-05, index_j1: 0.493154, index_j2: 0.815449,
    middle_j0: -0.0, middle_j1: 0.686692, middle_j2: 1.006424, ring_j0: -0.0, ring_j1: 0.686692, ring_j2: 1.006424,
    little_j0: -0.0, little_j1: 0.686692, little_j2: 1.006424}
  X_WO:
    xyz: [0.100106, -9.1e-05, 0.000277]
    rpy_deg: [-0.0008, -0.0545, 0.0038]
