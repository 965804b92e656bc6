# snapfit viz: rerun recordings of dataset trials (dataset=DIR trial=ID) or of a
# closed-loop episode (episode=PATH). Every trial / episode is its own recording
# in one .rrd; the viewer's recording list is the trial selector.
defaults:
  - _base
  - _self_

# dataset directory (trial mode)
dataset: null
# trial id, a list ([3,7] or "3,7") or all; null = every trial matching filter.* below
trial: null
# trial filters, each a value or a list: filter.part=usb_c filter.outcome=[jam,fracture].
# (Namespaced because `part`, `robot` and `split` are config groups of other commands:
# a bare `part=usb_c` would be read by hydra as a group choice.)
filter:
  part: null
  robot: null
  outcome: null
  split: null
  variant: null
  role: null
  annotation_source: null
# detector checkpoint directory: adds the streaming p(snap), threshold and detection events
checkpoint: null
# closed-loop episode file (episode mode; instead of dataset)
episode: null
# the .rrd to write (temp file + rename); not used with spawn=true
out: viz.rrd
# send to the native rerun viewer (spawned if none runs) instead of writing a file
spawn: false
# the viewer's gRPC port for spawn=true (an already running viewer there is reused)
port: 9876
