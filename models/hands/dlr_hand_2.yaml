# Hand description of the DLR Hand II (4 fingers, the paper's second hand, on DLR Justin; here on
# the KUKA LWR 4). Schema: pipeline/hand.py, HandDescription.
id: dlr_hand_2
name: DLR Hand II (4 fingers, 16 joints, 12 actuated)
model_url: package://grasp_transfer_sdf/dlr_hand_2.sdf
base_link: palm
links: [palm,
        thumb_proximal, thumb_middle, thumb_distal,
        index_proximal, index_middle, index_distal,
        middle_proximal, middle_middle, middle_distal,
        ring_proximal, ring_middle, ring_distal]
fingers:
  - {name: thumb, links: [thumb_proximal, thumb_middle, thumb_distal], tip_frame: thumb_tip}
  - {name: index, links: [index_proximal, index_middle, index_distal], tip_frame: index_tip}
  - {name: middle, links: [middle_proximal, middle_middle, middle_distal], tip_frame: middle_tip}
  - {name: ring, links: [ring_proximal, ring_middle, ring_distal], tip_frame: ring_tip}
actuated_joints: [thumb_j0, thumb_j1, thumb_j2,
                  index_j0, index_j1, index_j2,
                  middle_j0, middle_j1, middle_j2,
                  ring_j0, ring_j1, ring_j2]
coupled_joints:
  - {joint: thumb_j3, follows: thumb_j2}
  - {joint: index_j3, follows: index_j2}
  - {joint: middle_j3, follows: middle_j2}
  - {joint: ring_j3, follows: ring_j2}
joint_limits: {}
arm: kuka_lwr4
mount:
  # robots.md: 0.1041 m along the arm flange (the flange itself 0.078 m past J7).
  parent_frame: kuka_lwr4_link7
  xyz: [0.0, 0.0, 0.1821]
  rpy_deg: [0.0, 0.0, 0.0]
open_preshape:
  thumb_j1: 0.1
  index_j1: 0.1
  middle_j1: 0.1
  ring_j1: 0.1
gains: {kp: 6.0, kd: 0.12}
# The closing controller (schema: pipeline/hand.py, Closing): close along the flexion direction
# until contact stops the finger, then squeeze with grip_torque (N m; the drives' limit is 4 N m; the
# real hand's fingertips press up to about 30 N, some 4 N m over its 0.14 m fingers).
closing:
  speed: 1.0
  touch_torque: 0.03
  max_travel: 1.5
  fingers:
    thumb: {flexion: {thumb_j1: 1.0, thumb_j2: 1.0}, grip_torque: 3.5}
    index: {flexion: {index_j1: 1.0, index_j2: 1.0}, grip_torque: 3.0}
    middle: {flexion: {middle_j1: 1.0, middle_j2: 1.0}, grip_torque: 3.0}
    ring: {flexion: {ring_j1: 1.0, ring_j2: 1.0}, grip_torque: 3.0}
