# A trained svm checkpoint: `snapfit train model=svm dataset=... out=checkpoints/svm`
# (override the place with detector.path=DIR).
defaults:
  - checkpoint
  - _self_
label: svm
path: checkpoints/svm
