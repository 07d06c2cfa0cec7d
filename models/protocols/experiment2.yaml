# Experiment 2 (Fig. 12): learned on the full model, transferred to objects seen from two simulated
# depth views. Schema: pipeline/evaluate.py, Protocol.
description: tested on two depth views
partial: true
train_partial: false
other_poses: true
rows:
  - {hand: dlr_hit_2, demo: power-coke_bottle, objects: [spray_tin]}
  - {hand: dlr_hit_2, demo: pinch-dumpling_box, objects: [moisturiser, antiperspirant]}
