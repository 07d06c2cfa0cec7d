# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch-dumpling_box
name: pinch-dumpling_box
hand: dlr_hit_2
grasp_type: pinch
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, little, middle,
  ring, thumb)'
grip_fingers: [thumb, index, middle, ring, little]
object_motion: []
object:
  id: dumpling_box
  rest_pose: 4
  xy: [0.1, 0.0]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [-0.055, 0.022, 0.235]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.078, -0.055, 0.295]
    rpy_deg: [180.0, -0.0, 90.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.15, thumb_j2: 0.15, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.078, -0.055, 0.235]
    rpy_deg: [180.0, -0.0, 90.0]
  joints: {thumb_j0: -0.057872, thumb_j1: 0.171599, thumb_j2: 0.573814, index_j0: -0.046641, index_j1: 0.170184,
    index_j2: 0.555676, middle_j0: -0.050556, middle_j1: 0.116376, middle_j2: 0.504469, ring_j0: 0.158636, ring_j1: 0.250422,
    ring_j2: 0.570343, little_j0: 0.081984, little_j1: 0.391864, little_j2: 0.698425}
  X_WO:
    xyz: [0.09317, 0.032643, 0.085577]
    rpy_deg: [-151.286, 74.1244, 48.8544]
