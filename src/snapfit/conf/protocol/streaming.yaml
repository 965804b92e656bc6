# every window at stride 1; positive iff lag_min_s <= (window end - onset) <= lag_max_s
# values and sources: snapfit/loaders/config.py Protocol (this option changes only `name`)
defaults:
  - protocol_schema
  - _self_
name: streaming
