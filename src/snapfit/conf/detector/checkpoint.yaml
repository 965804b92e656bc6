# Any model-zoo checkpoint (`snapfit train ... out=DIR`; DIR or DIR/checkpoint), streamed at
# 100 Hz on the holding FR3-like arm's joint velocities, gated to the insertion phase.
name: checkpoint
label: checkpoint
path: ???
refractory_s: 1.0
tolerance_s: 0.3
