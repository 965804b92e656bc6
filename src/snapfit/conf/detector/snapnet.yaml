# A trained snapnet checkpoint: `snapfit train model=snapnet dataset=... out=checkpoints/snapnet`
# (override the place with detector.path=DIR).
defaults:
  - checkpoint
  - _self_
label: snapnet
path: checkpoints/snapnet
