defaults:
  - _base
  - _self_

dataset: ???             # dataset directory (a new metadata generation is committed)
labels: ???              # corrected label file (CSV/JSON: trial, onset_s, source[, outcome])
force: false             # replace labels that differ from the stored ones (history is kept)
default_source: manual   # source of rows that leave the column empty
