defaults:
  - _base
  - _self_

# the dataset directory to summarise
path: ???
