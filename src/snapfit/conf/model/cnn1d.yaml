# the common 1D-CNN of the sensor benchmark (paper Table III); layer sizes are ours
# Hyper-parameters and their sources: snapfit/models/config.py (CNN1DParams);
# override any of them here or on the command line (model.d_h=64), typed and range-checked.
defaults:
  - cnn1d_schema
  - _self_
name: cnn1d
