# The paper's scale: ~500 FR3 insertion trials at 20-100 mm/s over every part
seed: 0
role: insert
parts: [marker_cap, highlighter_cap, bottle_lid, usb_c, lens_frame, estop_button, cantilever_custom, annular_custom, torsional_custom]
speeds_mm_s: [20.0, 100.0]
n_trials: 500
workers: 2
shard_size: 20
annotation_jitter_ms: 10.0   # manual labels read off a 100 Hz plot: about +-1 sample (assumed sd)
hard_negative_frac: 0.1
misalign_sd_mm: 0.5
approach_s: [0.6, 1.0]
