defaults:
  - _base
  - _self_
  - mapping: paper_fr3   # conf/mapping/<name>.yaml, a hydra group: mapping.streams.imu.topic=/x works

# exactly one input: a file, a directory, a glob, or a list [a,b]
mcap: null
csv: null
parquet: null
out: ???                 # dataset directory (created, or appended to)
lerobot: null            # or: a LeRobot v3.0 dataset directory (snapfit/dataset/ingest_lerobot.py)

mapping_file: null       # a mapping YAML of your own instead of the group (same format)
labels: null             # sidecar label file (CSV/JSON: trial, onset_s, source); overrides topic labels
clock_offsets: null      # {stream: seconds its clock runs ahead}, overrides the mapping's clock_offset_s

split:
  by: none               # none (one trial) | topic (mapping.trials Bool topic) | gaps | table
  gap_s: 2.0             # by=gaps: silence on every stream that separates two trials
  min_trial_s: 0.5       # by=gaps: shorter bursts are not trials
  table: null            # by=table: CSV/JSON trial,start_s,stop_s[,part,robot,outcome,...];
                         #   times in s since the recording's first log time

resample:
  max_gap_s: 0.05        # longest dropout bridged by interpolation; longer -> null + flagged
  cutoff_hz: 40.0        # anti-alias low-pass for streams faster than 150 Hz (grid Nyquist 50 Hz)
  order: 8               # Butterworth order (phase=zero applies it forward and backward)
  decimate_above: 1.5    # streams faster than this x 100 Hz are low-passed before sampling
  phase: zero            # zero (filtfilt: no delay, ~1-2 samples of pre-ringing) | causal (as live)

table:                   # CSV / Parquet column names
  time: t                # seconds, any origin
  trial: trial           # a long table's trial column (ignored if absent)
  columns: null          # {channel: column} when columns are not named like channels

# trial metadata when neither a sidecar table nor exported metadata says otherwise
# (a dict, not top-level keys: `part` and `robot` are config groups of other commands)
meta:
  robot: null            # null: the mapping's robot
  part: null             # null: the mapping's part
  role: insert
  outcome_without_snap: no_engagement   # outcome of a trial without a snap label
first_trial_id: null     # null: 0 for a new dataset, next free id when appending
