# `snapfit bench aggregate dir=SWEEP`: rebuild tables/ and plots/ from a finished
# or partial sweep (or a `snapfit bench preset=...` output with one sweep per table).
defaults:
  - _base
  - _self_

# the sweep directory (hydra.sweep.dir) or a preset run's out dir
dir: ???
