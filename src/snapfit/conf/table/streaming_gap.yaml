# @package _global_
# The streaming gap the paper states in words: the 1D-CNN and SnapNet trained and
# evaluated on segmented windows and on every sliding window (window + event metrics).
#   snapfit bench -m table=streaming_gap
defaults:
  - override /modality: joint_velocity
  - override /split: random
hydra:
  sweeper:
    params:
      model: cnn1d,snapnet
      protocol: segmented,streaming
