# the paper's offline protocol: positives hold the whole transient, negatives from elsewhere
name: segmented
window: 50          # T samples = 500 ms at 100 Hz (paper)
pre_s: 0.05         # a positive window includes this much before the onset ...
transient_s: 0.25   # ... and this much after it
pos_stride: 2       # positive placements taken every 2 samples
neg_stride: 1       # negative candidates at every clean placement ...
guard_s: 0.1        # ... at least this clear of any transient
neg_per_trial: null # ... optionally thinned (seeded) to at most this many per trial
