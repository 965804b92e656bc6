# snapfit plot path=DATASET [out=DIR]: PNG grids of snap signatures per part + per modality
defaults:
  - _base
  - _self_

path: ???
out: null                    # default: <path>/plots
trial_id: null               # trial for the per-modality figure (default: first FR3 success)
window_s: [-0.3, 0.3]        # around the snap
n_joints: 3                  # most prominent joints per part
