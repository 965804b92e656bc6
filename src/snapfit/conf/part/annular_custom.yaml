# Custom 3D-printed annular two-stage ring: two beads, so the part latches twice (assumed).
name: annular_custom
taxonomy: {action: push_until_barrier, force_sensitivity: low, overshoot_propensity: low, geometry: annular}
mass_kg: 0.008
mate_mass_kg: 0.020
latches:
  - {start_mm: 0.5, engage_mm: 1.8, f_peak_N: 13.0, drop_mm: 0.6, shape: 1.2}
  - {start_mm: 3.2, engage_mm: 1.8, f_peak_N: 18.0, drop_mm: 0.6, shape: 1.2}
friction: {coulomb_N: 1.2, viscous_Ns_m: 6.0, static_ratio: 1.0}
end: {type: barrier, at_mm: 6.0, stiffness_N_m: 8.0e4, damping_Ns_m: 360.0}
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 5.8
capture_mm: 1.5
chamfer_stiffness_N_m: 4000.0
break_N: 60.0
modes: [[2200, 6.0, 1.0], [5600, 3.0, 0.5]]
