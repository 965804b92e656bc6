# @package _global_
# Table III: the common 1D-CNN on each sensor modality, segmented windows, 80/10/10,
# each beside the one-number floor (model=threshold) and MiniRocket (model=minirocket,
# the [tsc] extra) on the same modality.
#   snapfit bench -m table=sensor_modalities
defaults:
  - override /protocol: segmented
  - override /split: random
hydra:
  sweeper:
    params:
      model: cnn1d,threshold,minirocket
      modality: joint_velocity,joint_effort,load_axial,tactile,load_shear,microphone,accelerometer
