# Marker/pen cap pushed onto the pen body: annular snap bead, push until barrier.
# All force/travel numbers assumed (hand measurements of typical felt-tip marker caps:
# ~10-15 N to snap, bead ~0.3 mm over 2-3 mm of engagement).
name: marker_cap
taxonomy: {action: push_until_barrier, force_sensitivity: low, overshoot_propensity: low, geometry: annular}
mass_kg: 0.004          # cap, assumed
mate_mass_kg: 0.012     # pen body, assumed
latches:                # start/engage/drop in mm of depth after first contact
  - {start_mm: 0.5, engage_mm: 2.5, f_peak_N: 12.0, drop_mm: 0.5, shape: 1.3}
friction: {coulomb_N: 0.8, viscous_Ns_m: 5.0, static_ratio: 1.0}   # assumed
end: {type: barrier, at_mm: 4.2, stiffness_N_m: 1.0e5, damping_Ns_m: 400.0}  # pen shoulder, assumed
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 4.0            # nominal rest point (cap against shoulder)
capture_mm: 1.5         # chamfer/lead-in radius of the cap mouth, assumed
chamfer_stiffness_N_m: 4000.0   # lateral guiding stiffness inside the lead-in, assumed
break_N: 150.0          # PP cap cracks (assumed, well above any nominal force)
modes: [[3400, 5.0, 1.0], [6100, 2.5, 0.5]]   # [Hz, decay ms, rel. amplitude], assumed
