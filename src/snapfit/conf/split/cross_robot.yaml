# train/val on one robot, test on the other (FR3-like -> Heal-like)
# defaults of every key: snapfit/loaders/config.py SplitSpec
defaults:
  - split_schema
  - _self_
name: cross_robot
seed: 0
