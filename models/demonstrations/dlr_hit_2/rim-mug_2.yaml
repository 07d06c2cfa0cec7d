# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo rim-mug_2
name: rim-mug_2
hand: dlr_hit_2
grasp_type: rim
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, little, middle,
  ring, thumb)'
grip_fingers: [thumb, index, middle, ring, little]
object_motion: []
object:
  id: mug_2
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.0735, 0.022, 0.215]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.6, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring, little]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.0265, 0.022, 0.275]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.6, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.0265, 0.022, 0.215]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: -0.061743, thumb_j1: 0.900537, thumb_j2: 0.124396, index_j0: 0.02372, index_j1: 0.144791, index_j2: 0.378492,
    middle_j0: 0.013198, middle_j1: 0.124286, middle_j2: 0.402528, ring_j0: 0.08293, ring_j1: 0.179899, ring_j2: 0.396775,
    little_j0: 0.022433, little_j1: 0.266261, little_j2: 0.493753}
  X_WO:
    xyz: [0.104671, 0.014771, 0.020997]
    rpy_deg: [0.8884, -20.4076, 8.2198]
