# snapfit eval checkpoint=DIR dataset=DIR [split=...] [subset=test] [protocol=...] [out=FILE.json]
defaults:
  - _base
  - eval_schema           # snapfit/models/config.py EvalConf: typed, range-checked
  - _self_
  - split: random
  - protocol: null     # null: the protocol the checkpoint was trained with

checkpoint: ???
dataset: ???
subset: test          # which part of the split to evaluate: train | val | test | all (every trial, no split)
seed: 0               # negative subsampling of the segmented protocol
out: null             # optional metrics JSON path
curve: null           # path stem: latency vs false-alarm curve on `subset` -> STEM.csv + STEM.png

# event.* (tolerance_s, early_s, refractory_s, min_recall, max_fa_per_min): snapfit/models/config.py EventCfg
