# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo top-mug_1
name: top-mug_1
hand: dlr_hit_2
grasp_type: top
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, little, middle,
  ring, thumb)'
grip_fingers: [thumb, index, middle, ring, little]
object_motion: []
object:
  id: mug_1
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [-0.0415, -0.054, 0.235]
    rpy_deg: [180.0, 0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.154, -0.0415, 0.295]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.154, -0.0415, 0.235]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: -0.158436, thumb_j1: -2.4e-05, thumb_j2: 0.371148, index_j0: 0.147144, index_j1: -2.0e-06,
    index_j2: 0.403257, middle_j0: 0.222294, middle_j1: -1.0e-06, middle_j2: 0.401705, ring_j0: 0.21536, ring_j1: 0.094291,
    ring_j2: 0.492719, little_j0: 0.105681, little_j1: 0.322481, little_j2: 0.68248}
  X_WO:
    xyz: [0.09192, -0.039253, 0.006366]
    rpy_deg: [0.7997, 5.0974, 84.258]
