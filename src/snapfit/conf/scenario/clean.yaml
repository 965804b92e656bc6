# The earlier, deterministic world: rest -> approach -> snap -> stop after stop_delay ->
# short hold; no confounders, fixed posture, exact couplings. Kept to show what realism costs.
name: clean
