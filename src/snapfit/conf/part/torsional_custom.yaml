# Custom 3D-printed torsional latch: a lever on a torsion bar deflects as the part is pushed,
# then springs over the catch; the lever's return spring pushes back a little (assumed).
name: torsional_custom
taxonomy: {action: push_pull_until_release, force_sensitivity: high, overshoot_propensity: moderate, geometry: torsional}
mass_kg: 0.007
mate_mass_kg: 0.020
latches:
  - {start_mm: 0.5, engage_mm: 2.8, f_peak_N: 14.0, drop_mm: 1.2, shape: 0.8}
friction: {coulomb_N: 0.7, viscous_Ns_m: 4.0, static_ratio: 1.0}
end: {type: spring_return, at_mm: 4.5, preload_N: 2.0, spring_N_m: 800.0, bottom_mm: 6.0,
      stiffness_N_m: 8.0e4, damping_Ns_m: 360.0}
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 4.6
capture_mm: 1.5
chamfer_stiffness_N_m: 3000.0
break_N: 70.0           # PETG torsion-bar root (assumed)
modes: [[1800, 7.0, 1.0], [3900, 4.0, 0.6]]
