# USB Type-C plug into a receptacle: the resistance builds over most of the mating travel as
# the tongue spreads the contact springs and the side latches ride up, then the latches
# detent just before the plug bottoms. USB-C spec: insertion force 5-20 N, mating depth
# ~6.6 mm; the detent drop is tiny (assumed 0.15 mm), so the signature should come out
# "rapid but low-amplitude" (paper) — from this short drop, not from a hand-set gain.
name: usb_c
taxonomy: {action: push_until_barrier, force_sensitivity: high, overshoot_propensity: low, geometry: cantilever}
mass_kg: 0.008
mate_mass_kg: 0.020
latches:
  - {start_mm: 0.6, engage_mm: 5.6, f_peak_N: 11.0, drop_mm: 0.15, shape: 1.0}
friction: {coulomb_N: 1.5, viscous_Ns_m: 10.0, static_ratio: 1.0}   # shell sliding, assumed
# the metal shell bottoms in the receptacle right behind the detent (assumed)
end: {type: barrier, at_mm: 6.40, stiffness_N_m: 1.5e5, damping_Ns_m: 490.0}
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 6.33
capture_mm: 1.2         # USB-C shell lead-in + plug float in the grasp (assumed)
chamfer_stiffness_N_m: 8000.0
break_N: 45.0           # receptacle/plug damage force (assumed; USB-C spec max insertion 20 N)
modes: [[5200, 2.0, 1.0], [8300, 1.2, 0.4]]
