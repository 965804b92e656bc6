# leave one part out: test = every trial of `part`
# defaults of every key: snapfit/loaders/config.py SplitSpec
defaults:
  - split_schema
  - _self_
name: lopo
part: ???
seed: 0
