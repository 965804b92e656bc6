# Any model-zoo checkpoint (`snapfit train ... out=DIR`; DIR or DIR/checkpoint), streamed at
# 100 Hz on the holding FR3-like arm's joint velocities, gated to the insertion phase.
defaults:
  - _listen
  - _self_
name: checkpoint
label: checkpoint
path: ???
refractory_s: 1.0
# Alarm threshold on p. null (the default): the checkpoint's own threshold, i.e. its
# operating point (chosen by `snapfit train` on the validation trials' latency vs
# false-alarm curve, rule in snapfit/models/operating.py) when it stores one, else its
# window-F1 tau. A number here overrides it (the loop used a fixed 0.9 before issue 19).
threshold: null
