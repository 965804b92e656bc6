# A trained cnn1d checkpoint: `snapfit train model=cnn1d dataset=... out=checkpoints/cnn1d`
# (override the place with detector.path=DIR).
defaults:
  - checkpoint
  - _self_
label: cnn1d
path: checkpoints/cnn1d
