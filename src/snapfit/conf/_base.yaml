# Shared hydra settings: single runs write nothing of hydra's own into the cwd
# unless a command asks for an output dir; multiruns go under multirun/ with
# one numbered subdir per job (lightning-hydra-template style).
defaults:
  - override hydra/job_logging: stdout
  - override hydra/hydra_logging: disabled

hydra:
  run:
    dir: .
  output_subdir: null
  sweep:
    dir: multirun/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
