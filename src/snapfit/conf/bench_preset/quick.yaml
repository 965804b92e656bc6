# Every table on the quick synthetic dataset, runs early-stopped: the demo, < 3 min on 2 cores
# (placed at key `bench` by preset=quick).
tables: [methods, sensor_modalities, ablation, streaming_gap, detection_fr3, detection_heal, learning_curve]
threads_per_job: 1   # torch threads per job (joblib runs one job per core)
table_slots: 2       # sweeps (tables) run at once: a one-job table leaves no core idle
epochs: 20          # a generous cap: runs end by early stopping on validation F1 ...
patience: 2         # ... 2 epochs without a better one (results.csv: epochs, best_epoch)
curve_epochs: 3     # learning-curve epochs per fold (no early stopping; the figure only)
max_windows: 1500      # cap on training windows per job (positives kept, negatives thinned)
eval_every: 1        # validate every epoch
reuse: null          # dir of finished cells to reuse across tables (bench preset sets it)
heal:                # Heal-like trials for the cross-robot table (synthetic dataset only)
  n_trials: 25       # paper's Heal table: 15 trials for each of its 5 parts
  parts: [marker_cap, highlighter_cap, usb_c, lens_frame, estop_button]
  seed: 1            # other draws than the FR3-like synthesis
