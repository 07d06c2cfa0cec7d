# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch-dumpling_box
name: pinch-dumpling_box
hand: dlr_hit_2
grasp_type: pinch
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, little,
  middle, ring, thumb)'
grip_fingers: [thumb, index, middle, ring, little]
object_motion: [0.0002, 0.049]
object:
  id: dumpling_box
  rest_pose: 4
  xy: [0.1, 0.0]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [-0.022, -0.042, 0.31]
    rpy_deg: [180.0, 0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.142, -0.022, 0.37]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.15, thumb_j2: 0.15, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.142, -0.022, 0.31]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: 1.3e-05, thumb_j1: 0.238616, thumb_j2: 0.239541, index_j0: -0.000137, index_j1: 0.109289, index_j2: 0.010905,
    middle_j0: -0.000175, middle_j1: 0.116583, middle_j2: 0.01767, ring_j0: -0.000275, ring_j1: 0.109131, ring_j2: 0.010524,
    little_j0: 0.002374, little_j1: 0.311383, little_j2: 0.212845}
  X_WO:
    xyz: [0.124997, -0.000127, 0.075039]
    rpy_deg: [165.5529, 89.903, -14.4193]
