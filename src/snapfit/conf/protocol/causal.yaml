# deployment protocol (issue 19): positive only while the snap onset is among the window's
# last few samples, so a detector learns to fire within 50 ms of the onset, not on old snaps.
# positive iff lag_min_s <= (window end - onset) <= lag_max_s; lags in [0, lag_min_s) and
# (lag_max_s, lag_max_s + gap_s] (default: while the onset is in the window) are left out;
# every other window of the trial is a negative,
# and those with first contact, release, stop, fracture or a confounder in their last hard_s
# are kept however neg_stride / neg_per_trial thin the rest.
# other values and sources: snapfit/loaders/config.py Protocol (LAGS holds the same two
# lags as the Python API's default for name=causal; tests/loaders/test_causal.py checks both)
defaults:
  - protocol_schema
  - _self_
name: causal
# lag_min_s = the signal chain's delay, rounded up to whole 100 Hz samples:
#   anti-alias filter (sim/sensors.py AntiAlias: 4th-order Butterworth, 35 Hz, at 1 kHz)
#   group delay 11.8 ms at DC (12.3 ms at 10 Hz, 14.2 ms at 20 Hz; scipy.signal.group_delay,
#   recomputed in tests/loaders/test_causal.py), plus one 100 Hz sample (10 ms) for the
#   decimation: 21.8 ms -> 3 samples. A label onset is rounded to the nearest row (+-5 ms),
#   so 3 rows after it the transient has been through the filter for >= 25 ms.
lag_min_s: 0.03
# the last positive window ends 5 samples = 50 ms after the (label) onset
lag_max_s: 0.05
