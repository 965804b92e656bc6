# Stiff position control (the paper's baseline): a high-gain Cartesian servo on both arms.
name: position
k_trans: 30000.0   # N/m, 15x K0 (assumed; the loop runs stably up to 1e6: README stiffness sweep)
k_rot: 300.0       # N m/rad, assumed
d_rot: 5.0         # N m s/rad, assumed
