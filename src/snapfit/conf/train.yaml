# snapfit train model=<name> dataset=DIR out=DIR2 [modality=...] [protocol=...] [split=...]
defaults:
  - _base
  - train_schema@train
  - event_schema@event
  - latch_counter_schema@latch_counter
  - _self_
  - model: snapnet
  - modality: joint_velocity
  - protocol: segmented
  - split: random

# dataset directory or registered name
dataset: ???
# output directory: metrics.json + checkpoint/
out: ???

# train.* (epochs, batch_size, lr, patience, seed, threads, focal_alpha/gamma, max_windows,
# progress, eval_batch, curve, logger=csv|tensorboard: a per-epoch log in out/logs/) and
# event.* (tolerance_s, early_s, refractory_s): values and sources
# in snapfit/models/config.py (TrainConfig, EventCfg); typed and range-checked at compose time.
