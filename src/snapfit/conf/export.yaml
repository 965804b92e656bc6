defaults:
  - _base
  - _self_
  - mapping: paper_fr3   # conf/mapping/<name>.yaml, a hydra group: mapping.streams.imu.topic=/x works

format: mcap             # mcap (ROS 2 messages, out=FILE.mcap) | lerobot (LeRobot v3.0, out=DIR)
dataset: ???             # dataset directory
trial: all               # a trial id, a list [3,7], or all
out: ???                 # FILE.mcap (format=mcap) or a new directory (format=lerobot)
mapping_file: null       # a mapping YAML of your own instead of the group (same format)
start_time_s: 1700000000.0   # ROS time of the first trial's first sample
gap_s: 1.0               # pause between consecutive trials on the timeline
