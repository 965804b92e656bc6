# snapfit train model=<name> dataset=DIR out=DIR2 [modality=...] [protocol=...] [split=...]
defaults:
  - _base
  - _self_
  - model: snapnet
  - modality: joint_velocity
  - protocol: segmented
  - split: random

# dataset directory or registered name
dataset: ???
# output directory: metrics.json + checkpoint/
out: ???

train:
  epochs: 60          # paper: 500, converged by ~30; early stopping ends runs sooner
  batch_size: 64      # paper
  lr: 0.001           # paper (Adam)
  patience: 10        # epochs without a better validation F1
  seed: 0
  threads: 1
  focal_alpha: 0.25   # paper
  focal_gamma: 2.0    # paper
  max_windows: null   # cap on training windows (keeps positives, thins negatives)
  progress: true
  eval_batch: 1024

# event metrics (streaming every test trial at stride 1)
event:
  tolerance_s: 0.5    # an onset counts as detected by an event within this time after it
  early_s: 0.05       # ... or this much before it (annotation jitter)
  refractory_s: 1.0   # no second event within this time
