defaults:
  - _base
  - _self_
  - mapping: paper_fr3   # conf/mapping/<name>.yaml, a hydra group: mapping.streams.imu.topic=/x works

# exactly one input: a file, a directory, a glob, or a list [a,b]
bag: null                # ROS 1 .bag, rosbag2 (.db3 / .mcap / bag directory) or MCAP; a folder of them
mcap: null               # the same as bag= (its name before ROS 1 / rosbag2 support)
csv: null
parquet: null
out: ???                 # dataset directory (created, or appended to)
dry_run: false           # true: check topics, read and plan every trial, print the plan, write nothing

manifest: null           # CSV/YAML, one row per recording: file,part,outcome,speed_mm_s,robot,role,split,...
split_seed: 0            # seed of the per-part train/val/test draw for trials the manifest gives no split
lerobot: null            # or: a LeRobot v3.0 dataset directory (snapfit/dataset/ingest_lerobot.py)

mapping_file: null       # a mapping YAML of your own instead of the group (same format)
labels: null             # label file (CSV/JSON: trial or file, onset_s, source[, outcome]); overrides topic labels
label_time: recording    # onset_s counts from: recording (its first message) | absolute (ROS time, s)
                         #   | trial (the cropped trial start: moves when a stream starts late)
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
  speed_mm_s: null       # null: unknown (stored as null, not 0)
  misalignment_mm: null
first_trial_id: null     # null: 0 for a new dataset, next free id when appending
