# snapfit closedloop [controller=position|impedance|vic] [detector=oracle|none|checkpoint|snapnet|...]
#                    [part=lens_frame|usb_c|...] [trials=15] [misalignment_mm=0.8] [vic.schedule=printed]
# Bimanual pick / transport / insert (paper: "Experimental Setup"); `-m` sweeps end with one
# table for the whole sweep (multirun/closedloop/<date>/table.md|csv, contact_force.png).
defaults:
  - _base
  - closedloop_schema     # snapfit/closedloop/config.py: types and ranges, checked at compose time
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
# a snapfit/1 dataset of the episodes (hold role, the holding arm's joint velocities the
# detector is fed, the label onsets): training data recorded in the loop; null: none
save_dataset: null
# its snap_times: label (the depth crossing the latch's peak, the synthesis's label) or
# snap_through (the end of the latch drop, where the holding arm starts to move)
save_dataset_onsets: label
# Perception error: where arm 2 believes the mate's groove is. Lateral (perpendicular to
# the insertion axis): Gaussian, this sd (mm) per axis, and the mate's axis tilted by a
# Gaussian of tilt_error_mrad sd per axis. Scale (assumed): a hand-eye calibrated camera at
# ~0.5 m localises a fiducial to ~0.5 mm and a few mrad (the order hand-eye calibration
# papers report, e.g. Tsai & Lenz 1989, IEEE T-RA 5(3): ~1 mm, ~0.1 deg); 0.5 mm is also
# the synthesis's misalign_sd_mm (conf/synth_preset).
misalignment_mm: 0.5
tilt_error_mrad: 3.0
# ... and along the insertion axis: uniform in +- this (mm); it shifts arm 2's staging and
# end-of-insertion keyframes p2^(3), p2^(4).
depth_error_mm: 0.5
robots: [fr3, heal]       # arm 1 holds the mate, arm 2 inserts the part (the paper's platform)

# ds.* (DS planner), vic.* (stiffness schedule) and layout.* (work cell) are overridable
# too; their values and sources live with their dataclasses (snapfit/sim/ds.py DSParams,
# snapfit/sim/vic.py VICParams, snapfit/sim/layout.py Layout), not repeated here.

episode:
  settle_s: 1.0           # keep simulating this long after the insertion ends / VIC triggers
  phase3_timeout_s: 40.0  # insertion phase longer than this: stuck (no snap)
  hold_lock_mm: 1.0       # arm 1 converges to p1^(4) (DS) until arm 2 is this close to contact
  max_s: 150.0

hydra:
  callbacks:
    closedloop_table:
      _target_: snapfit.closedloop.app.SweepTable
