# Hand description of the Allegro hand (right, 4 fingers, 16 actuated joints), from Drake's model
# package (package drake_models, BSD), mounted on Drake's KUKA iiwa14. Nothing of it is modelled
# here: the model, its collision boxes and spheres, limits (0.7 N m per joint) and damping are Drake's.
id: allegro
name: Allegro hand, right (4 fingers, 16 joints, all actuated)
model_url: package://drake_models/allegro_hand_description/sdf/allegro_hand_description_right.sdf
base_link: hand_root
# The palm and every link with collision geometry (Drake's model omits link_13's, the thumb's
# small second knuckle).
links: [hand_root,
        link_12, link_14, link_15,
        link_0, link_1, link_2, link_3,
        link_4, link_5, link_6, link_7,
        link_8, link_9, link_10, link_11]
fingers:
  - {name: thumb, links: [link_12, link_14, link_15]}
  - {name: index, links: [link_0, link_1, link_2, link_3]}
  - {name: middle, links: [link_4, link_5, link_6, link_7]}
  - {name: ring, links: [link_8, link_9, link_10, link_11]}
actuated_joints: [joint_12, joint_13, joint_14, joint_15,
                  joint_0, joint_1, joint_2, joint_3,
                  joint_4, joint_5, joint_6, joint_7,
                  joint_8, joint_9, joint_10, joint_11]
coupled_joints: []
joint_limits: {}
arm: iiwa14
mount:
  # On the iiwa's flange (45 mm past link 7's frame), the palm facing along the flange's +x.
  parent_frame: iiwa_link_7
  xyz: [0.0, 0.0, 0.045]
  rpy_deg: [0.0, 0.0, 0.0]
# The thumb turned to oppose the fingers (joint_12 is its rotation towards the palm).
open_preshape:
  joint_12: 1.0
# Drake's Allegro model limits every joint to 0.7 N m: a stiff drive reaches that limit 0.18 rad past
# contact (at kp 1.5 the power grasp lifted 1 of 11 YCB trials, at 4.0 3 of 12; noise-level, kept).
gains: {kp: 4.0, kd: 0.05}
# The closing controller (schema: pipeline/hand.py, Closing): close along the flexion direction
# until contact stops the finger, then squeeze with grip_torque (N m along the direction; Drake's
# model limits every joint to 0.7 N m).
closing:
  speed: 1.0
  touch_torque: 0.02
  max_travel: 1.5
  fingers:
    thumb: {flexion: {joint_13: 0.5, joint_14: 1.0, joint_15: 1.0}, grip_torque: 0.9}
    index: {flexion: {joint_1: 1.0, joint_2: 1.0, joint_3: 1.0}, grip_torque: 0.9}
    middle: {flexion: {joint_5: 1.0, joint_6: 1.0, joint_7: 1.0}, grip_torque: 0.9}
    ring: {flexion: {joint_9: 1.0, joint_10: 1.0, joint_11: 1.0}, grip_torque: 0.9}
