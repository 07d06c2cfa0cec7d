# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo power-dumpling_box
name: power-dumpling_box
hand: dlr_hit_2
grasp_type: power
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, thumb)'
grip_fingers: [thumb, index, middle]
object_motion: []
object:
  id: dumpling_box
  rest_pose: 2
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [0.0, -0.045, 0.23]
    rpy_deg: [180.0, 0.0, 90.0]
  approach_distance: 0.08
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.1, -0.045, 0.31]
    rpy_deg: [180.0, -0.0, 90.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.1, -0.045, 0.23]
    rpy_deg: [180.0, -0.0, 90.0]
  joints: {thumb_j0: 0.261801, thumb_j1: 0.043058, thumb_j2: 0.528135, index_j0: 0.095496, index_j1: 0.298414, index_j2: 0.630351,
    middle_j0: 0.217911, middle_j1: 0.491341, middle_j2: 0.635897, ring_j0: 0.021801, ring_j1: 0.652711, ring_j2: 0.803755,
    little_j0: -4.4e-05, little_j1: 0.600241, little_j2: 0.799767}
  X_WO:
    xyz: [0.090269, 0.080103, 0.06277]
    rpy_deg: [-94.7922, 7.9078, -77.0079]
