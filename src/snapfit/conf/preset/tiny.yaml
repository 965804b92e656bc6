# @package _global_
# A preset sets the scale of every stage at once; each stage owns its part.
defaults:
  - /synth_preset/tiny@synth
  - /bench_preset/tiny@bench
