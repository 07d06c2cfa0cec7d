# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo rim-water_glass
name: rim-water_glass
hand: dlr_hit_2
grasp_type: rim
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, ring, thumb)'
object:
  id: water_glass
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.0475, 0.022, 0.23]
    rpy_deg: [180.0, 0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [0.0, 0.0, 1.0]
  preshape: {thumb_j1: 0.6, thumb_j2: 0.0}
  closed: {thumb_j1: 1.3, thumb_j2: 0.3, index_j1: 0.3, index_j2: 0.5, middle_j1: 0.3, middle_j2: 0.5, ring_j1: 0.3,
    ring_j2: 0.5, little_j1: 0.3, little_j2: 0.5}
approach:
- label: h_t
  X_WH:
    xyz: [0.0525, 0.022, 0.29]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: 0.0, thumb_j1: 0.6, thumb_j2: 0.0, index_j0: 0.0, index_j1: 0.1, index_j2: 0.0, middle_j0: 0.0,
    middle_j1: 0.1, middle_j2: 0.0, ring_j0: 0.0, ring_j1: 0.1, ring_j2: 0.0, little_j0: 0.0, little_j1: 0.1, little_j2: 0.0}
- label: h_g
  X_WH:
    xyz: [0.0525, 0.022, 0.23]
    rpy_deg: [180.0, -0.0, 0.0]
  joints: {thumb_j0: -0.045552, thumb_j1: 0.937693, thumb_j2: 0.070723, index_j0: 0.005851, index_j1: 0.165848,
    index_j2: 0.405316, middle_j0: 0.094467, middle_j1: 0.117539, middle_j2: 0.352469, ring_j0: 0.06323, ring_j1: 0.151482,
    ring_j2: 0.402247, little_j0: 0.0, little_j1: 0.300096, little_j2: 0.49982}
  X_WO:
    xyz: [0.120703, 0.019407, 0.012033]
    rpy_deg: [-1.815, -13.9638, 28.9447]
