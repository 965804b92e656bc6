# ~20 short trials in seconds, for tests
seed: 0
role: insert
parts: [marker_cap, usb_c, lens_frame, estop_button, annular_custom]
speeds_mm_s: [40.0, 100.0]
n_trials: 20
workers: 1
shard_size: 5
annotation_jitter_ms: 0.0
hard_negative_frac: 0.1
misalign_sd_mm: 0.5
approach_s: [0.6, 0.7]
