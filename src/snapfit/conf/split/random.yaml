# 80/10/10 by trial, stratified by part; seed null = the split stored with the dataset
# defaults of every key: snapfit/loaders/config.py SplitSpec
defaults:
  - split_schema
  - _self_
name: random
