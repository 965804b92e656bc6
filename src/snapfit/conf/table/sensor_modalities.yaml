# @package _global_
# Table III: the common 1D-CNN on each sensor modality, segmented windows, 80/10/10.
#   snapfit bench -m table=sensor_modalities
defaults:
  - override /model: cnn1d
  - override /protocol: segmented
  - override /split: random
hydra:
  sweeper:
    params:
      modality: joint_velocity,joint_effort,load_axial,tactile,load_shear,microphone,accelerometer
