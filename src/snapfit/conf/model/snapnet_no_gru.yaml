# SnapNet ablation (paper Table V): no_gru
# Hyper-parameters and their sources: snapfit/models/config.py (SnapNetParams);
# override any of them here or on the command line (model.d_h=64), typed and range-checked.
defaults:
  - snapnet_schema
  - _self_
name: snapnet_no_gru
