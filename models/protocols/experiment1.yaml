# Experiment 1 of the protocol (../shared/reference/evaluation-protocol.md; the paper's Table II and
# Figs. 6-11): full object models. Each row is one demonstration (of its hand), tried on its own
# object (the training rows, in the demonstrated resting pose and then the others) and on the novel
# objects listed. YCB objects join for the grasp types they suit. The DLR Hand II rows are the
# paper's DLR Justin rows. Schema: pipeline/evaluate.py, Protocol.
description: full object models
partial: false
train_partial: false
other_poses: true
rows:
  - {hand: dlr_hit_2, demo: pinch_support-tablet_tube, objects: [coke_bottle, drops_box, herring_tin, toothpaste_tube]}
  - {hand: dlr_hit_2, demo: pinch_support-coke_bottle, objects: [tablet_tube]}
  - {hand: dlr_hit_2, demo: pinch-coke_bottle,
     objects: [tablet_tube, toothpaste_tube, "package://drake_models/ycb/005_tomato_soup_can.sdf"]}
  - {hand: dlr_hit_2, demo: power-dumpling_box,
     objects: [herring_tin, chocsticks_box, "package://drake_models/ycb/004_sugar_box.sdf"]}
  - {hand: dlr_hit_2, demo: rim-water_glass, objects: [tea_cup_1, tea_cup_2]}
  - {hand: dlr_hit_2, demo: rim-mug_2, objects: [tea_cup_1, tea_cup_2]}
  - {hand: dlr_hand_2, demo: handle-mug_1, objects: [mug_2]}
  - {hand: dlr_hand_2, demo: handle-mug_2, objects: [mug_1]}
  - {hand: dlr_hand_2, demo: top-mug_1, objects: [water_glass, mug_2, mug_3]}
  - {hand: dlr_hand_2, demo: pinch_support-coke_bottle, objects: [tablet_tube]}
