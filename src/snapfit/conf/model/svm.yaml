# SVM baseline (Doltsinis et al. 2019), reconstructed: window features + RBF SVC
# Hyper-parameters and their sources: snapfit/models/config.py (SVMParams);
# override any of them here or on the command line (model.d_h=64), typed and range-checked.
defaults:
  - svm_schema
  - _self_
name: svm
