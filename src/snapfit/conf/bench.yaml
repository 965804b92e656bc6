# `snapfit bench`: the paper's tables as hydra multiruns (see snapfit/benchmarks/bench.py).
#   snapfit bench -m table=sensor_modalities          one table, one multirun
#   snapfit bench -m modality=joint_velocity,tactile  any sweep of the train groups
#   snapfit bench preset=quick                        every table of the preset, then the wall time
# The groups are the ones `snapfit train` composes, so a job trains exactly what
# `snapfit train` would with the same overrides.
defaults:
  - _base
  - _self_
  - model: cnn1d
  - modality: joint_velocity
  - protocol: segmented
  - split: random
  - preset: quick
  - table: null
  # local parallelism: joblib's default n_jobs=-1 is one job per core (and
  # bench.threads_per_job torch threads each); hydra.launcher.n_jobs=N to change it,
  # hydra/launcher=submitit_slurm for a cluster
  - override hydra/launcher: joblib

# a snapfit dataset directory or registered name; null = the preset's synthetic
# dataset, synthesised once into $SNAPFIT_CACHE (default ~/.cache/snapfit)
dataset: null
# robots of the synthetic dataset (dataset=null): the cross-robot table adds heal
robots: [fr3]
# where `snapfit bench preset=...` (no -m) puts one sweep per table, tables/ and plots/
out: multirun/bench/${now:%Y-%m-%d_%H-%M-%S}
# training seeds per cell: every sweep gets a train.seed axis 0..seeds-1 (the dataset and
# its split stay fixed), and the tables show mean +- 95% CI over seeds (one seed: the value)
seeds: 1
# "module:function" called as fn(job_config, out_dir) -> metrics dict in every job
runner: snapfit.models.train:run

# handed to the runner, whose TrainConfig / EventCfg (snapfit/models/config.py) fill the rest
# (so a bench job trains what `snapfit train` would); the preset sets the scale
train:
  seed: 0           # swept by `seeds` (hydra.sweeper.params below)
  epochs: ${bench.epochs}
  patience: ${bench.patience}
  threads: ${bench.threads_per_job}
  max_windows: ${bench.max_windows}
  eval_every: ${bench.eval_every}
  progress: false   # two jobs' progress bars would interleave
  curve: false      # test F1 after every epoch: the learning-curve table only
event: {}

hydra:
  sweep:
    dir: multirun/bench/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      # a sweep axis like any other; a table's params add theirs beside it, and a
      # command-line train.seed=... replaces it
      train.seed: range(0,${seeds})
  callbacks:
    aggregate:
      _target_: snapfit.benchmarks.callback.AggregateCallback
