# snapfit demo: the whole story on a small synthetic dataset, in minutes on a laptop.
#   synthesise + bench tables (every model, every modality, streaming) -> hold-role data and
#   SnapNet -> closed-loop lens-frame comparison (position / fixed impedance / VIC + SnapNet)
#   -> report/ with report.md, PNGs and .rrd recordings
defaults:
  - _base
  - _self_

out: report            # the report directory (replaced as a whole at the end)
seed: 0                # one seed for every stage: same seed -> same numbers
preset: quick          # dataset + bench scale (conf/preset/<name>.yaml)
closedloop_trials: 5   # lens-frame episodes per insertion scheme (paper: 15)
closedloop_threshold: 0.9  # the loop's alarm level for this SnapNet. The checkpoint's own
                       # operating point (the detector default) is chosen on the hold-role
                       # validation trials, of which the quick preset has too few: it picked
                       # 0.1 and VIC halted on false alarms in 5 of 5 episodes (this session)
snapnet_train:         # the closed loop's SnapNet (trained on hold-role trials, every window:
  epochs: 40           # a 4000-window cap gave a detector that false-triggered before contact
  patience: 10         # in every episode). It ends by early stopping on validation F1 (epoch
                       # 11 on the quick preset, seed 0; 40 is only a cap). Validation F1 is
                       # 1.0 from epoch 1 on this data: patience 5 stopped at epoch 6, and
                       # that detector missed the snap in 1 of 5 VIC episodes (10: 5 of 5)
highlight_trials: 2    # test trials recorded to .rrd with the detector's predictions
workers: 2             # processes for synthesis and the closed loop
