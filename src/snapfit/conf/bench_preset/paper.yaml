# Every table on the paper-scale synthetic dataset, < 30 min on 2 cores (placed at key
# `bench` by preset=paper). The paper trains 500 epochs and says SnapNet converges by ~30:
# early stopping on validation F1 stops long before 500.
tables: [sensor_modalities, methods, ablation, streaming_gap, detection_fr3, detection_heal, learning_curve]
n_jobs: 2            # hydra joblib workers
threads_per_job: 1   # torch threads per job (n_jobs x threads <= cores)
epochs: 40
patience: 8
curve_epochs: 30    # learning-curve epochs per fold (no early stopping)
max_windows: 20000   # cap on training windows per job
reuse: null          # dir of finished cells to reuse across tables (bench preset sets it)
