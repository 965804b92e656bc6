# MiniRocket (Dempster et al. 2021): aeon's MiniRocket transform + a ridge (or logistic)
# classifier. Needs the [tsc] extra (aeon). Hyper-parameters and their sources:
# snapfit/models/config.py (MiniRocketParams); override them here or on the command line
# (model.n_kernels=2000, model.classifier=logistic), typed and range-checked.
defaults:
  - minirocket_schema
  - _self_
name: minirocket
