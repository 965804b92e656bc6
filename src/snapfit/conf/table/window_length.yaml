# @package _global_
# Issue 19's trade-off: window length T against event latency and false alarms, for
# SnapNet and the 1D-CNN trained with the causal protocol (positive only within 50 ms of
# the onset). T = 14, 30 (the authors' public ROS node: window 30), 50 (the paper's).
# Event columns are at each checkpoint's operating point (chosen on validation trials by
# the event.* rule: lowest p95 latency with recall >= 0.95 and <= 1 false alarm/min).
#   snapfit bench -m table=window_length preset=paper seeds=3 dataset=DIR
# Not in the presets' table lists (18 jobs at seeds=3): run it on its own.
defaults:
  - override /model: snapnet
  - override /modality: joint_velocity
  - override /protocol: causal
  - override /split: random
  - _self_
# each epoch draws its own capped negatives from the whole training pool (bench.max_windows
# per epoch, the preset's cost): with 3 positives per onset the causal pool is ~126 000
# windows on the paper data. SnapNet T=50, seed 0: one fixed 8 000-window draw, test AUPRC
# 0.65 and 2.6 FA/min at its tau; drawn afresh each epoch, 0.70 and 2.0 FA/min (event
# recall 41/54 in both; README "Latency")
train:
  resample: true
hydra:
  sweeper:
    params:
      model: snapnet,cnn1d
      protocol.window: 14,30,50
