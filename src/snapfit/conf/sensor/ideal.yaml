# Noise-free, wide-band sensors (for physics tests and ablations): same classes, no noise.
defaults:
  - default
  - _self_
load_cell: {noise_N: 0.0, cutoff_hz: 450.0, resolution_N: 1.0e-6, offset_sd_N: 0.0, drift_sd_N_s: 0.0}
accelerometer: {noise_density_ug: 0.0, bias_mg: 0.0, lsb_ug: 0.001}
fsr: {noise_N: 0.0, creep_per_s: 0.0, drift_per_decade: 0.0, hysteresis: 0.0}
couplings: null             # no per-trial coupling draws
