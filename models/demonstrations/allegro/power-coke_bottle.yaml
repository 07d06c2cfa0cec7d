# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by
#   grasp-transfer record --demo power-coke_bottle
name: power-coke_bottle
hand: allegro
grasp_type: power
source: 'recorded in Drake simulation by grasp-transfer record (fingers touching at h_g: index, middle, ring, thumb)'
grip_fingers: [thumb, index, middle, ring]
object_motion: []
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
  joints: {joint_12: 0.940931, joint_13: 1.068927, joint_14: 0.807007, joint_15: 1.140233, joint_0: 0.038797, joint_1: 1.265668,
    joint_2: 0.849164, joint_3: 0.99314, joint_4: -0.013034, joint_5: 1.326456, joint_6: 0.739242, joint_7: 1.110484,
    joint_8: -0.047015, joint_9: 1.24931, joint_10: 0.859453, joint_11: 0.985375}
  X_WO:
    xyz: [0.087886, 0.020168, -0.000524]
    rpy_deg: [-0.1822, -0.0406, 26.7209]
