# Water-bottle flip lid: annular snap onto the neck, push/pull until release. The thin lid
# skirt flexes after the snap (soft seat), so it overshoots moderately (assumed values).
name: bottle_lid
taxonomy: {action: push_pull_until_release, force_sensitivity: low, overshoot_propensity: moderate, geometry: annular}
mass_kg: 0.010
mate_mass_kg: 0.030
latches:
  - {start_mm: 0.5, engage_mm: 2.0, f_peak_N: 22.0, drop_mm: 1.0, shape: 1.2}
friction: {coulomb_N: 1.5, viscous_Ns_m: 8.0, static_ratio: 1.0}
end: {type: barrier, at_mm: 4.3, stiffness_N_m: 2.0e4, damping_Ns_m: 180.0}  # flexible skirt
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 4.0
capture_mm: 2.5
chamfer_stiffness_N_m: 3000.0
break_N: 180.0
modes: [[1900, 8.0, 1.0], [4300, 4.0, 0.5]]
