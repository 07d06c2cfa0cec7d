# The default scenario. Every field and its meaning: pipeline/scenario.py.
# Override any of it from the command line with --scenario FILE and --scenario-text 'YAML'.
hand: dlr_hit_2
# The arm: empty, the one the hand description names (arm: kuka_lwr4 for both DLR hands).
arm: ''
directives: package://grasp_transfer_models/scenes/workcell.dmd.yaml
seed: 0
scripted_grasp:
  object_radius: 0.0325
  object_height: 0.12
  object_mass: 0.2
  object_xy: [0.1, 0.0]
  # Hand pointing down over the cylinder (H's z along world -z), palm side towards world +x:
  # the four fingers on the cylinder's near side, the thumb closing from the far side.
  X_WH:
    xyz: [0.052, 0.022, 0.22]
    rpy_deg: [180.0, 0.0, 0.0]
  # Targets past first contact, so the drives squeeze.
  closed:
    thumb_j1: 1.2
    thumb_j2: 0.8
    index_j1: 0.5
    index_j2: 0.8
    middle_j1: 0.5
    middle_j2: 0.8
    ring_j1: 0.5
    ring_j2: 0.8
    little_j1: 0.5
    little_j2: 0.8
