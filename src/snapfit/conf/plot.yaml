# snapfit plot dataset=DIR [out=DIR2]: PNG grids of snap signatures per part + per modality
defaults:
  - _base
  - _self_

dataset: null
path: null                   # deprecated alias of dataset= (kept for one release)
out: null                    # default: <dataset>/plots
trial_id: null               # trial for the per-modality figure (default: first FR3 success)
window_s: [-0.3, 0.3]        # around the snap
n_joints: 3                  # most prominent joints per part
