# Every table on the paper-scale synthetic dataset, < 30 min on 2 cores (placed at key
# `bench` by preset=paper). The paper trains 500 epochs and says SnapNet converges by ~30:
# early stopping on validation F1 ends runs long before 500.
# Plan order: Table III (the largest) starts as soon as Table IV, whose cells it reuses, ends
tables: [methods, sensor_modalities, ablation, streaming_gap, detection_fr3, detection_heal, learning_curve]
threads_per_job: 1   # torch threads per job (joblib runs one job per core)
table_slots: 2       # sweeps (tables) run at once: a one-job table leaves no core idle
epochs: 30           # max epochs per job (early stopping on validation F1)
patience: 5
curve_epochs: 20     # learning-curve epochs per fold (no early stopping)
max_windows: 8000       # cap on training windows per job (positives kept, negatives thinned)
eval_every: 2        # validate every 2nd epoch (and the last): a validation pass costs ~40 % of a
                     # 1D-CNN job (README "Measured performance"); the learning curve keeps 1
reuse: null          # dir of finished cells to reuse across tables (bench preset sets it)
heal:                # Heal-like trials for the cross-robot table (synthetic dataset only)
  n_trials: 75       # paper's Heal table: 15 trials for each of its 5 parts
  parts: [marker_cap, highlighter_cap, usb_c, lens_frame, estop_button]
  seed: 1            # other draws than the FR3-like synthesis
