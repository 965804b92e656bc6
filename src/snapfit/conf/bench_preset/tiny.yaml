# Benchmark scale for tests: one table, one epoch (placed at key `bench` by preset=tiny).
tables: [methods]
threads_per_job: 1   # torch threads per job (joblib runs one job per core)
table_slots: 1       # sweeps (tables) run at once (quick and paper run 2)
epochs: 1           # max epochs per job (early stopping on validation F1)
patience: 1
curve_epochs: 2     # learning-curve epochs per fold (no early stopping)
max_windows: 600      # cap on training windows per job (positives kept, negatives thinned)
eval_every: 1        # validate every epoch
reuse: null          # dir of finished cells to reuse across tables (bench preset sets it)
heal:                # Heal-like trials for the cross-robot table (synthetic dataset only)
  n_trials: 10       # paper's Heal table: 15 trials for each of its 5 parts
  parts: [marker_cap, highlighter_cap, usb_c, lens_frame, estop_button]
  seed: 1            # other draws than the FR3-like synthesis
