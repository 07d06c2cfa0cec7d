# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo power-dumpling_box
name: power-dumpling_box
hand: dlr_hit_2
grasp_type: power
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, little,
  middle, ring, thumb)'
grip_fingers: [thumb, index, middle, ring, little]
object_motion: [0.0004, 0.0078]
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
  joints: {thumb_j0: -0.000146, thumb_j1: 0.138238, thumb_j2: 0.145242, index_j0: 0.00011, index_j1: 0.127645, index_j2: 0.028778,
    middle_j0: 7.0e-05, middle_j1: 0.134876, middle_j2: 0.035851, ring_j0: 3.0e-06, ring_j1: 0.127404, ring_j2: 0.028626,
    little_j0: -2.5e-05, little_j1: 0.105193, little_j2: 0.006306}
  X_WO:
    xyz: [0.100093, -0.025163, 0.050321]
    rpy_deg: [-90.0357, -0.0365, 0.0343]
