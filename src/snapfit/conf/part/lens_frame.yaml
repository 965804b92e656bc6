# Lens pressed into an eyewear frame groove: push without barrier — after the snap the lens
# can travel on (overshoot) until the frame's far rim stops it softly.
name: lens_frame
taxonomy: {action: push_without_barrier, force_sensitivity: high, overshoot_propensity: high, geometry: annular}
mass_kg: 0.012
mate_mass_kg: 0.025
latches:
  - {start_mm: 0.3, engage_mm: 1.6, f_peak_N: 11.0, drop_mm: 0.9, shape: 1.5}
friction: {coulomb_N: 1.0, viscous_Ns_m: 4.0, static_ratio: 1.0}
end: {type: none, at_mm: 3.6, stiffness_N_m: 6000.0, damping_Ns_m: 100.0}   # soft far rim, assumed
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 2.9            # nominal rest: lens bevel in the groove
capture_mm: 1.0
chamfer_stiffness_N_m: 3000.0
# clearance_mm (wedging past the lead-in, see snapfit/sim/parts.py) is left unset: the
# Heal-like arm of the collection world reaches contact 0.6-0.7 mm off sideways even when
# aligned (its tool tilt), so any sub-mm clearance would wedge every Heal-like lens trial.
# Derived from the paper's lens-frame ablation: position control fails 9/15 with
# F_max 25.1+-3.8 N -> F_break ~ 25.1 - 0.25*3.8 = 24.1 N; fixed impedance fails 4/15 with
# 22.4+-4.2 N -> 22.4 + 0.62*4.2 = 25.0 N. Mean 24.5 N.
break_N: 24.5
modes: [[4100, 4.0, 1.0], [7300, 2.0, 0.7]]
