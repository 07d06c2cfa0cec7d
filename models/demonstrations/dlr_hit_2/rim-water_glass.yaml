# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo rim-water_glass
name: rim-water_glass
hand: dlr_hit_2
grasp_type: rim
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, thumb)'
object:
  id: water_glass
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.107, 0.04, 0.245]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.2, index_j1: 0.45, index_j2: 0.7, middle_j1: 0.45, middle_j2: 0.7, ring_j1: 0.45, ring_j2: 0.7,
    little_j1: 0.45, little_j2: 0.7}
  closed: {thumb_j1: 1.0, thumb_j2: 0.3, index_j1: 0.8, index_j2: 1.1, middle_j1: 0.8, middle_j2: 1.1, ring_j1: 0.8,
    ring_j2: 1.1, little_j1: 0.8, little_j2: 1.1}
approach:
- label: h_t
  X_WH:
    xyz: [-0.007, 0.04, 0.305]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.2, thumb_j2: 0.15, index_j0: 0.0, index_j1: 0.45, index_j2: 0.7, middle_j0: 0.0,
    middle_j1: 0.45, middle_j2: 0.7, ring_j0: 0.0, ring_j1: 0.45, ring_j2: 0.7, little_j0: 0.0, little_j1: 0.45,
    little_j2: 0.7}
- label: h_g
  X_WH:
    xyz: [-0.007, 0.04, 0.245]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: -0.015107, thumb_j1: 0.332726, thumb_j2: 0.073617, index_j0: 0.085914, index_j1: 0.578012,
    index_j2: 1.078569, middle_j0: -4.0e-06, middle_j1: 0.800025, middle_j2: 1.099847, ring_j0: -5.0e-06, ring_j1: 0.800026,
    ring_j2: 1.099847, little_j0: -5.0e-06, little_j1: 0.800027, little_j2: 1.099847}
  X_WO:
    xyz: [0.100632, -0.008854, 0.00056]
    rpy_deg: [3.6087, -5.6794, -25.5369]
