# Benchmark scale for tests: one table, one epoch (placed at key `bench` by preset=tiny).
tables: [sensor_modalities]
n_jobs: 2            # hydra joblib workers
threads_per_job: 1   # torch threads per job (n_jobs x threads <= cores)
epochs: 1
patience: 1
curve_epochs: 2     # learning-curve epochs per fold (no early stopping)
max_windows: 600     # cap on training windows per job
reuse: null          # dir of finished cells to reuse across tables (bench preset sets it)
