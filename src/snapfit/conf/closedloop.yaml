# snapfit closedloop [controller=position|impedance|vic] [detector=oracle|none|checkpoint|snapnet|...]
#                    [part=lens_frame|usb_c|...] [trials=15] [misalignment_mm=0.8] [vic.schedule=printed]
# Bimanual pick / transport / insert (paper: "Experimental Setup"); `-m` sweeps end with one
# table for the whole sweep (multirun/closedloop/<date>/table.md|csv, contact_force.png).
defaults:
  - _base
  - _self_
  - controller: vic
  - detector: oracle
  - part: lens_frame      # any conf/part/<name> (the sim's catalog; its name field is used)

trials: 15                # the paper's ablation uses 15 per scheme
seed: 0                   # trial k uses rng([seed, k]): same config + seed -> same episode
workers: 1                # processes over trials (joblib); results do not depend on it
out: closedloop-out       # single runs; a multirun writes into each job's hydra dir
save_episodes: true       # episodes/trial-XXX (episode.json + timeseries.parquet) for `snapfit viz`
plots: true
# Perception error: arm 2's staging pose is off by a random lateral offset, uniform in a disc of
# this radius (mm) perpendicular to the insertion axis (paper: "sub-millimeter misalignments").
misalignment_mm: 0.8
# ... and along the insertion axis: where arm 2 believes the groove entry is, uniform in
# +- this (mm); it shifts arm 2's staging and end-of-insertion keyframes p2^(3), p2^(4).
depth_error_mm: 0.5
robots: [fr3, heal]       # arm 1 holds the mate, arm 2 inserts the part (the paper's platform)

ds:                       # the authors' public defaults
  k1: 5.0
  k2: 10.0
  eta: 0.5
  eps: 1.0e-3
  alpha_min: 1.0
  alpha_max: 5.0
  delta: 1.0e-2           # m
  switch_z: 0.99          # phase switch when all active arms have z_i > 0.99
  rate_hz: 100.0
  lookahead_s: 0.01       # the authors' internal integration step dt
  k_rot: 2.0

vic:                      # paper "Experimental Setup"
  k0: 2000.0              # N/m
  kf: 100.0               # N/m
  lam: 10.0               # 1/s
  alpha: 2.0              # D = alpha sqrt(K)
  schedule: intended      # intended: Kf+(K0-Kf)e^{-l(t-ts)}; printed: the paper's eq. as typeset

layout:                   # work cell (m, world); assumed bench layout, arms facing each other
  base_hold: [0.0, 0.0, 0.0]
  base_insert: [1.1, 0.0, 0.0]
  assembly: [0.52, 0.0, 0.50]     # arm 1's tool tip while it holds the mate (p1^(3) = p1^(4));
                                  # at z = 0.40 the FR3 cannot point its tool at arm 2 (IK fails)
  rest_hold: [0.40, -0.12, 0.48]  # p1^(1)
  rest_insert: [0.72, 0.12, 0.48] # p2^(1)
  fixture_hold: [0.46, -0.08, 0.36]   # p1^(2): where the mate is picked
  fixture_insert: [0.68, 0.08, 0.36]  # p2^(2): where the part is picked
  approach_gap_mm: 6.0    # staging p2^(3): part interface this far before the groove entry
  # p2^(4): commanded depth beyond the seat. Arm 1 holds at K0, so arm 2 must push it back
  # f/K0 to load the latch with f: 5.5 mm at the nominal 11 N, 6.9 mm at the strongest part
  # (+25 %), +0.5 mm depth error, -1.0 mm (the latch peaks 1.0 mm before the seat) -> 6.4 mm
  # at least; with a 1.5x margin on the push, 10 mm (assumed). The post-snap push under
  # fixed impedance grows with it, the latch force does not: see fmax_vs_overtravel.png.
  overtravel_mm: 10.0
  mate_depth_mm: 8.0      # arm 1 tool tip -> groove entry (frame held by its edge), assumed

episode:
  settle_s: 1.0           # keep simulating this long after the insertion ends / VIC triggers
  phase3_timeout_s: 40.0  # insertion phase longer than this: stuck (no snap)
  hold_lock_mm: 1.0       # arm 1 converges to p1^(4) (DS) until arm 2 is this close to contact
  max_s: 150.0

hydra:
  callbacks:
    closedloop_table:
      _target_: snapfit.sim.closedloop.SweepTable
