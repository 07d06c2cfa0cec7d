# Hand description of the DLR-HIT II. Everything the pipeline knows about a hand comes from a file
# like this one (schema: pipeline/hand.py, HandDescription); a new hand is a new file.
id: dlr_hit_2
name: DLR-HIT II (5 fingers, 20 joints, 15 actuated)
model_url: package://grasp_transfer_sdf/dlr_hit_2.sdf
base_link: palm
# The hand parts H_i that get contact models (Sec. III): the palm and every phalanx.
links: [palm,
        thumb_proximal, thumb_middle, thumb_distal,
        index_proximal, index_middle, index_distal,
        middle_proximal, middle_middle, middle_distal,
        ring_proximal, ring_middle, ring_distal,
        little_proximal, little_middle, little_distal]
# Fingers: a name and the links that count as that finger when counting fingers in contact.
fingers:
  - {name: thumb, links: [thumb_proximal, thumb_middle, thumb_distal], tip_frame: thumb_tip}
  - {name: index, links: [index_proximal, index_middle, index_distal], tip_frame: index_tip}
  - {name: middle, links: [middle_proximal, middle_middle, middle_distal], tip_frame: middle_tip}
  - {name: ring, links: [ring_proximal, ring_middle, ring_distal], tip_frame: ring_tip}
  - {name: little, links: [little_proximal, little_middle, little_distal], tip_frame: little_tip}
actuated_joints: [thumb_j0, thumb_j1, thumb_j2,
                  index_j0, index_j1, index_j2,
                  middle_j0, middle_j1, middle_j2,
                  ring_j0, ring_j1, ring_j2,
                  little_j0, little_j1, little_j2]
# Coupled joints: q[joint] = multiplier * q[follows] + offset (the model's drake:mimic too).
coupled_joints:
  - {joint: thumb_j3, follows: thumb_j2}
  - {joint: index_j3, follows: index_j2}
  - {joint: middle_j3, follows: middle_j2}
  - {joint: ring_j3, follows: ring_j2}
  - {joint: little_j3, follows: little_j2}
# Joint limits of the actuated joints; an empty map takes the model's own limits.
joint_limits: {}
# Where the hand sits on the arm: the hand-base frame relative to the arm's mount frame.
arm: kuka_lwr4
mount:
  # 0.1563 m from J7 of the LWR: flange 78 mm, plates, a force-torque sensor and the adapter.
  parent_frame: kuka_lwr4_link7
  xyz: [0.0, 0.0, 0.1563]
  rpy_deg: [0.0, 0.0, 0.0]
# Open pre-shape (radians) of the actuated joints; unlisted joints are 0.
open_preshape:
  thumb_j1: 0.15
  thumb_j2: 0.15
  index_j1: 0.1
  middle_j1: 0.1
  ring_j1: 0.1
  little_j1: 0.1
# In-plant PD gains of the joint drives (N m / rad, N m s / rad).
gains: {kp: 4.0, kd: 0.08}
# The closing controller (schema: pipeline/hand.py, Closing): each finger closes along its flexion
# direction at `speed` until its drive senses `touch_torque` along the way (contact stops it), then
# squeezes with grip_torque (N m along the direction; the drives' limit is 2 N m per joint). The
# touch torque is well above what moving a finger freely takes (its joint damping, 0.005 N m at
# 1 rad/s), low enough to sense a contact near the knuckle. The abduction joints (j0) hold their
# value. A fingertip's grip force is roughly grip_torque / 0.1 m.
closing:
  speed: 1.0
  touch_torque: 0.02
  max_travel: 1.5
  fingers:
    thumb: {flexion: {thumb_j1: 1.0, thumb_j2: 1.0}, grip_torque: 1.6}
    index: {flexion: {index_j1: 1.0, index_j2: 1.0}, grip_torque: 1.2}
    middle: {flexion: {middle_j1: 1.0, middle_j2: 1.0}, grip_torque: 1.2}
    ring: {flexion: {ring_j1: 1.0, ring_j2: 1.0}, grip_torque: 1.2}
    little: {flexion: {little_j1: 1.0, little_j2: 1.0}, grip_torque: 1.2}
