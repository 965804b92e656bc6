n_trials: 1
