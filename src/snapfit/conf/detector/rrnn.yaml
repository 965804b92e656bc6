# A trained rrnn checkpoint: `snapfit train model=rrnn dataset=... out=checkpoints/rrnn`
# (override the place with detector.path=DIR).
defaults:
  - checkpoint
  - _self_
label: rrnn
path: checkpoints/rrnn
