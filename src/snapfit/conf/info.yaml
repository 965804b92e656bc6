# snapfit info dataset=DIR
defaults:
  - _base
  - _self_

# the dataset directory to summarise
dataset: null
path: null            # deprecated alias of dataset= (kept for one release)
