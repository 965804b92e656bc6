defaults:
  - _base
  - _self_

dataset: ???             # dataset directory
trial: ???               # a trial id, a list [3,7], or all
out: ???                 # FILE.mcap
mapping: paper_fr3       # the reverse of this mapping decides topics, types and fields
start_time_s: 1700000000.0   # ROS time of the first trial's first sample
gap_s: 1.0               # pause between consecutive trials on the timeline
