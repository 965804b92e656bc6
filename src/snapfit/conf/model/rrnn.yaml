# R-RNN baseline (Cui et al. 2023), reconstructed: residual stacked GRUs over all channels
# Hyper-parameters and their sources: snapfit/models/config.py (RRNNParams);
# override any of them here or on the command line (model.d_h=64), typed and range-checked.
defaults:
  - rrnn_schema
  - _self_
name: rrnn
