# k folds by trial, stratified by part; test = fold `fold`, val = 10% of the rest
# defaults of every key: snapfit/loaders/config.py SplitSpec
defaults:
  - split_schema
  - _self_
name: kfold
seed: 0
