# Every table on the quick synthetic dataset with few epochs: the demo, < 3 min on 2 cores
# (placed at key `bench` by preset=quick).
tables: [sensor_modalities, methods, ablation, streaming_gap, detection_fr3, detection_heal, learning_curve]
n_jobs: 2            # hydra joblib workers
threads_per_job: 1   # torch threads per job (n_jobs x threads <= cores)
epochs: 6
patience: 3
curve_epochs: 6     # learning-curve epochs per fold (no early stopping)
max_windows: 3000    # cap on training windows per job
reuse: null          # dir of finished cells to reuse across tables (bench preset sets it)
