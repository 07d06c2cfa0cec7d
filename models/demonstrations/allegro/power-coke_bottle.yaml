# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo power-coke_bottle
name: power-coke_bottle
hand: allegro
grasp_type: power
source: 'recorded in Drake simulation by grasp-transfer record (fingers stopped by contact at h_g: index, middle,
  ring, thumb)'
grip_fingers: [thumb, index, middle, ring]
object_motion: [0.0, 0.0867]
object:
  id: coke_bottle
  rest_pose: 0
  xy: [0.1, 0.0]
  yaw_deg: 0.0
recording:
  X_PH:
    xyz: [-0.0555, 0.1, 0.07]
    rpy_deg: [90.0, -0.0, 0.0]
  approach_distance: 0.06
  approach_direction_H: [1.0, 0.0, 0.0]
  preshape: {}
  grip_fingers: [thumb, index, middle, ring]
  closing_speed: 0.3
approach:
- label: h_t
  X_WH:
    xyz: [-0.0155, 0.1, 0.07]
    rpy_deg: [90.0, -0.0, 0.0]
  joints: {joint_12: 1.0, joint_13: 0.0, joint_14: 0.0, joint_15: 0.0, joint_0: 0.0, joint_1: 0.0, joint_2: 0.0,
    joint_3: 0.0, joint_4: 0.0, joint_5: 0.0, joint_6: 0.0, joint_7: 0.0, joint_8: 0.0, joint_9: 0.0, joint_10: 0.0,
    joint_11: 0.0}
- label: h_g
  X_WH:
    xyz: [0.0445, 0.1, 0.07]
    rpy_deg: [90.0, -0.0, 0.0]
  joints: {joint_12: 1.0, joint_13: 0.264162, joint_14: 0.52554, joint_15: 0.526891, joint_0: 3.2e-05, joint_1: 0.829355,
    joint_2: 0.82883, joint_3: 0.830553, joint_4: -8.1e-05, joint_5: 0.840043, joint_6: 0.838897, joint_7: 0.840578,
    joint_8: -3.4e-05, joint_9: 0.82898, joint_10: 0.828243, joint_11: 0.829837}
  X_WO:
    xyz: [0.100143, 0.000167, -0.000154]
    rpy_deg: [0.0544, -0.0703, 0.0549]
