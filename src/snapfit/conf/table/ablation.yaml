# @package _global_
# Table V: SnapNet without attention, GRU or CNN, on joint velocity, 80/10/10.
#   snapfit bench -m table=ablation
defaults:
  - override /modality: joint_velocity
  - override /protocol: segmented
  - override /split: random
hydra:
  sweeper:
    params:
      model: snapnet,snapnet_no_attention,snapnet_no_gru,snapnet_no_cnn
