# the paper's offline protocol: positives hold the whole transient, negatives from elsewhere
# values and sources: snapfit/loaders/config.py Protocol (this option changes only `name`)
defaults:
  - protocol_schema
  - _self_
name: segmented
