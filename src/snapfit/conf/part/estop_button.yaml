# Emergency-stop mushroom button: push until the latch releases (snap), then the return spring
# pushes back until the plunger bottoms. Actuation ~20-30 N is typical for 22 mm e-stops
# (IEC 60947-5-5 units; assumed 24 N).
name: estop_button
taxonomy: {action: push_pull_until_release, force_sensitivity: low, overshoot_propensity: low, geometry: cantilever}
mass_kg: 0.030          # the pressing pad held by the gripper, assumed
mate_mass_kg: 0.080
latches:
  - {start_mm: 1.0, engage_mm: 2.5, f_peak_N: 24.0, drop_mm: 1.0, shape: 1.1}
friction: {coulomb_N: 0.6, viscous_Ns_m: 3.0, static_ratio: 1.0}
end: {type: spring_return, at_mm: 4.5, preload_N: 6.0, spring_N_m: 1500.0, bottom_mm: 6.5,
      stiffness_N_m: 1.0e5, damping_Ns_m: 400.0}
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 4.8
capture_mm: 6.0         # 40 mm mushroom head: lateral error never jams (assumed)
chamfer_stiffness_N_m: 0.0
break_N: 300.0
modes: [[1500, 10.0, 1.0], [3300, 6.0, 0.6]]
