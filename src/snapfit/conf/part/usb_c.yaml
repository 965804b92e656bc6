# USB Type-C plug into a receptacle: friction of the contact springs over most of the travel,
# then the side latches detent just before the plug bottoms. USB-C spec: insertion force
# 5-20 N, mating depth ~6.6 mm; the detent travel and drop are tiny (assumed 0.15 mm), so the
# signature is "rapid but low-amplitude" (paper) — it must emerge from this short travel.
name: usb_c
taxonomy: {action: push_until_barrier, force_sensitivity: high, overshoot_propensity: low, geometry: cantilever}
mass_kg: 0.008
mate_mass_kg: 0.020
latches:
  - {start_mm: 5.6, engage_mm: 0.6, f_peak_N: 7.0, drop_mm: 0.15, shape: 1.0}
friction: {coulomb_N: 3.0, viscous_Ns_m: 10.0, static_ratio: 1.0}   # contact springs, assumed
# the plug's TPE overmould meets the device face: a soft, lossy seat (assumed)
end: {type: barrier, at_mm: 6.45, stiffness_N_m: 8.0e3, damping_Ns_m: 60.0}
seat_mm: 6.35
capture_mm: 1.2         # USB-C shell lead-in + plug float in the grasp (assumed)
chamfer_stiffness_N_m: 8000.0
break_N: 45.0           # receptacle/plug damage force (assumed; USB-C spec max insertion 20 N)
modes: [[5200, 2.0, 1.0], [8300, 1.2, 0.4]]
