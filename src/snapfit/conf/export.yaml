defaults:
  - _base
  - _self_
  - mapping: paper_fr3   # conf/mapping/<name>.yaml, a hydra group: mapping.streams.imu.topic=/x works

dataset: ???             # dataset directory
trial: ???               # a trial id, a list [3,7], or all
out: ???                 # FILE.mcap
mapping_file: null       # a mapping YAML of your own instead of the group (same format)
start_time_s: 1700000000.0   # ROS time of the first trial's first sample
gap_s: 1.0               # pause between consecutive trials on the timeline
