# Experiment 3 (Fig. 13): learned from two depth views of the stapler and transferred to objects seen
# the same way (the paper's text calls this grasp a rim grasp, its figure a pinch).
# Schema: pipeline/evaluate.py, Protocol.
description: learned and tested on two depth views
partial: true
train_partial: true
other_poses: true
rows:
  - {hand: dlr_hit_2, demo: pinch-stapler, objects: [wooden_bowl, cutlery_holder]}
