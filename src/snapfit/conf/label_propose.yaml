defaults:
  - _base
  - _self_

dataset: ???             # dataset directory
out: null                # label file to write (CSV); null: <dataset>-labels-proposed.csv beside it
modality: joint_velocity # the paper's SnapNet modality: snaps show as joint-velocity transients
threshold: 8.0           # robust z-score of the sample-to-sample change that counts as a transient
min_separation_s: 0.5    # two proposals in one trial are at least this far apart
max_per_trial: 1         # most parts latch once; raise for multi-latch parts
alternatives: 2          # weaker candidates listed per row (column `alternatives`) to pick from
