# Custom 3D-printed PLA cantilever hook (assumed design: 12 mm beam, 0.8 mm undercut).
name: cantilever_custom
taxonomy: {action: push_until_barrier, force_sensitivity: high, overshoot_propensity: low, geometry: cantilever}
mass_kg: 0.006
mate_mass_kg: 0.020
latches:
  - {start_mm: 0.5, engage_mm: 2.2, f_peak_N: 19.0, drop_mm: 0.6, shape: 1.0}   # linear beam
friction: {coulomb_N: 0.8, viscous_Ns_m: 4.0, static_ratio: 1.0}
end: {type: barrier, at_mm: 3.8, stiffness_N_m: 8.0e4, damping_Ns_m: 360.0}
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 3.6
capture_mm: 1.2
chamfer_stiffness_N_m: 4000.0
break_N: 55.0           # PLA beam root at ~4% strain (assumed)
modes: [[2500, 5.0, 1.0], [4700, 3.0, 0.5]]
