# @package _global_
# Table IV: SnapNet against the SVM and R-RNN baselines on joint velocity, 80/10/10,
# the one-number floor (model=threshold) every learned model must clear, and MiniRocket
# (model=minirocket, the [tsc] extra), a fast time-series-classification baseline.
#   snapfit bench -m table=methods
defaults:
  - override /modality: joint_velocity
  - override /protocol: segmented
  - override /split: random
hydra:
  sweeper:
    params:
      model: threshold,svm,rrnn,minirocket,snapnet
