# Any model-zoo checkpoint (`snapfit train ... out=DIR`; DIR or DIR/checkpoint), streamed at
# 100 Hz on the holding FR3-like arm's joint velocities, gated to the insertion phase.
defaults:
  - _listen
  - _self_
name: checkpoint
label: checkpoint
path: ???
refractory_s: 1.0
# Alarm threshold on p. In the loop a false alarm halts the insertion (premature_halt) and
# a later alarm costs only milliseconds, so the loop runs at a precision operating point,
# not at the window-F1 tau the checkpoint was calibrated to; null = the checkpoint's tau.
threshold: 0.9
