# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo top-mug_1
name: top-mug_1
hand: dlr_hand_2
grasp_type: top
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, thumb)'
grip_fingers: [thumb, index, middle]
object_motion: []
object:
  id: mug_1
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 90.0
recording:
  X_PH:
    xyz: [-0.0415, -0.03, 0.26]
    rpy_deg: [180.0, 0.0, 90.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.0, thumb_j2: 0.0}
  grip_fingers: [thumb, index, middle, ring]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.13, -0.0415, 0.32]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.0, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.13, -0.0415, 0.26]
    rpy_deg: [180.0, -0.0, 180.0]
  joints: {thumb_j0: 0.465456, thumb_j1: 0.455017, thumb_j2: 0.458724, index_j0: 0.310635, index_j1: 0.129197, index_j2: 0.558662,
    middle_j0: 0.154488, middle_j1: 0.550729, middle_j2: 0.846866, ring_j0: 0.000322, ring_j1: 0.600428, ring_j2: 0.899612}
  X_WO:
    xyz: [0.109071, -0.021706, 0.010804]
    rpy_deg: [-2.2512, 15.6177, 23.0275]
