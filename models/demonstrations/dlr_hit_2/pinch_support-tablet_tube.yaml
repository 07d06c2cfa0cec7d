# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo pinch_support-tablet_tube
name: pinch_support-tablet_tube
hand: dlr_hit_2
grasp_type: pinch_support
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, thumb)'
grip_fingers: [thumb, index, middle]
object_motion: [0.001, 4.2197]
object:
  id: tablet_tube
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.027, 0.02, 0.22]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.5, thumb_j2: 0.35}
  grip_fingers: [thumb, index, middle]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [0.073, 0.02, 0.28]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.5, thumb_j2: 0.35, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.073, 0.02, 0.22]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: -0.000788, thumb_j1: 0.522988, thumb_j2: 0.373831, index_j0: -0.000354, index_j1: 0.11649,
    index_j2: 0.017779, middle_j0: 0.002166, middle_j1: 0.096285, middle_j2: -0.0, ring_j0: -0.0, ring_j1: 0.1,
    ring_j2: -0.0, little_j0: -0.0, little_j1: 0.1, little_j2: 0.0}
  X_WO:
    xyz: [0.100293, 0.000614, -0.000243]
    rpy_deg: [-0.0748, -2.9137, 3.0254]
