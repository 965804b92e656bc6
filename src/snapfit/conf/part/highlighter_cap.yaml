# Highlighter cap: larger annular bead than the marker cap, push until barrier (assumed values).
name: highlighter_cap
taxonomy: {action: push_until_barrier, force_sensitivity: low, overshoot_propensity: low, geometry: annular}
mass_kg: 0.006
mate_mass_kg: 0.016
latches:
  - {start_mm: 0.8, engage_mm: 3.0, f_peak_N: 17.0, drop_mm: 0.8, shape: 1.4}
friction: {coulomb_N: 1.2, viscous_Ns_m: 6.0, static_ratio: 1.0}
end: {type: barrier, at_mm: 5.6, stiffness_N_m: 1.0e5, damping_Ns_m: 400.0}
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 5.4
capture_mm: 2.0
chamfer_stiffness_N_m: 4000.0
break_N: 160.0
modes: [[2800, 6.0, 1.0], [5200, 3.0, 0.6]]
