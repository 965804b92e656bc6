# Event-triggered VIC: K0 until the first detection, then the holding arm's insertion-axis
# stiffness follows vic.schedule with D = vic.alpha sqrt(K); the inserting arm stops.
name: vic
k_trans: ${vic.k0}
k_rot: 30.0
d_rot: 1.5
