# @package _global_
# The paper's FR3 hardware table ("14/15 (93.3%)" per part, overall recall): SnapNet on
# joint velocity, events from streaming every held-out trial at 100 Hz. The paper ran
# 15 trials per part; a 4-fold split holds out a quarter of each part's trials (about
# 14 per part on the paper preset). Only FR3-like test trials are counted.
#   snapfit bench -m table=detection_fr3
defaults:
  - override /model: snapnet
  - override /modality: joint_velocity
  - override /protocol: segmented
  - override /split: kfold
  - _self_
split:
  k: 4
  fold: 0
hydra:
  sweeper:
    params:
      model: snapnet
