# Fixed Cartesian impedance K0 on both arms (the paper's constant-gain baseline).
name: impedance
k_trans: ${vic.k0}   # N/m
k_rot: 30.0          # N m/rad, assumed (orientation held)
d_rot: 1.5           # N m s/rad, assumed
