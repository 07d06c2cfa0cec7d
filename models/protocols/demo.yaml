# `grasp-transfer demo`: per hand, three of its demonstrations (or one on three objects), each
# transferred to an object it was not demonstrated on; demo runs the rows of the hand it is given,
# with the transfer and the baseline, one seed. (As an evaluate protocol it adds the training rows.)
# Schema: pipeline/evaluate.py, Protocol.
description: the main job, one transfer per row
partial: false
train_partial: false
other_poses: false
rows:
  - {hand: dlr_hit_2, demo: rim-water_glass, objects: [tea_cup_1]}
  - {hand: dlr_hit_2, demo: pinch-coke_bottle, objects: [toothpaste_tube]}
  - {hand: dlr_hit_2, demo: power-dumpling_box, objects: [herring_tin]}
  - {hand: dlr_hand_2, demo: handle-mug_1, objects: [mug_2]}
  - {hand: dlr_hand_2, demo: top-mug_1, objects: [water_glass]}
  - {hand: dlr_hand_2, demo: pinch_support-coke_bottle, objects: [tablet_tube]}
  - {hand: allegro, demo: power-coke_bottle,
     objects: ["package://drake_models/ycb/006_mustard_bottle.sdf", "package://drake_models/ycb/005_tomato_soup_can.sdf",
               "package://drake_models/ycb/010_potted_meat_can.sdf"]}
