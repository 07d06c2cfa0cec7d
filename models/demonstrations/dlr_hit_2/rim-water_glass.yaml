# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo rim-water_glass
name: rim-water_glass
hand: dlr_hit_2
grasp_type: rim
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, thumb)'
grip_fingers: [thumb, index]
object_motion: [0.0001, 0.0023]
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
  joints: {thumb_j0: 0.000191, thumb_j1: 0.097268, thumb_j2: 0.104489, index_j0: 2.0e-06, index_j1: 0.493143, index_j2: 0.815444,
    middle_j0: -0.0, middle_j1: 1.44066, middle_j2: 1.134464, ring_j0: -0.0, ring_j1: 1.44066, ring_j2: 1.134464,
    little_j0: -0.0, little_j1: 1.44066, little_j2: 1.134464}
  X_WO:
    xyz: [0.100106, -9.2e-05, 0.000276]
    rpy_deg: [-0.0009, -0.0544, 0.0037]
