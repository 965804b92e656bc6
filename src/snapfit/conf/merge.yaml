# snapfit merge out=DIR sources=[A,B,...]   (see snapfit/dataset/merge.py)
# One dataset from several with disjoint trial ids: the sources' data files are moved
# (or hard-linked) into out=, never re-encoded; only new meta/ is written.
defaults:
  - _base
  - merge_schema             # snapfit/dataset/merge.py MergeConf: types and ranges
  - _self_

out: ???                     # the new dataset directory (must not exist yet)
sources: ???                 # dataset directories, on the filesystem of out=
mode: move                   # move: rename the data files (the sources are used up) | link: hard links (the sources stay)
splits: reassign             # reassign: the default seeded 80/10/10 per part over all trials | keep: each source's split
verify: true                 # validate every source in full (checksums, contents) before moving, and the result
