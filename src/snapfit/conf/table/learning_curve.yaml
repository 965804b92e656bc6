# @package _global_
# The paper's learning curve: SnapNet's test F1 after every epoch, mean +- std over five
# folds. No early stopping here (patience = epochs), so every fold runs every epoch.
#   snapfit bench -m table=learning_curve
defaults:
  - override /model: snapnet
  - override /modality: joint_velocity
  - override /protocol: segmented
  - override /split: kfold
  - _self_
train:
  curve: true   # test F1 after every epoch
  epochs: ${bench.curve_epochs}
  patience: ${bench.curve_epochs}
  eval_every: 1   # a point on the curve every epoch
hydra:
  sweeper:
    params:
      split.fold: 0,1,2,3,4
      # the spread is over the five folds (the paper's); `seeds=N` adds no axis here
      train.seed: 0
