# Lens pressed into an eyewear frame groove: push without barrier — after the snap the lens
# can travel on (overshoot) until the frame's far rim stops it softly.
name: lens_frame
taxonomy: {action: push_without_barrier, force_sensitivity: high, overshoot_propensity: high, geometry: annular}
mass_kg: 0.012
mate_mass_kg: 0.025
# the latch starts where the lip's chamfer (the lead-in, geometry below) ends: 0.7 mm
latches:
  - {start_mm: 0.7, engage_mm: 1.6, f_peak_N: 11.0, drop_mm: 0.9, shape: 1.5}
friction: {coulomb_N: 1.0, viscous_Ns_m: 4.0, static_ratio: 1.0}
end: {type: none, at_mm: 4.0, stiffness_N_m: 6000.0, damping_Ns_m: 100.0}   # soft far rim, assumed
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 3.3            # nominal rest: lens bevel in the groove (lead-in + 2.6 mm, as before)
# Contact geometry (snapfit/sim/parts.py): clearance = (bore - diameter)/2 = 0.3 mm and
# capture = clearance + lead-in * tan(chamfer) = 1.0 mm follow from it.
geometry:
  diameter_mm: 40.0     # the lens disc of the sim (r = 20 mm)
  bore_mm: 40.6         # frame rim opening before the groove: 0.3 mm radial play (assumed:
                        # lens edging tolerance of order +-0.1-0.2 mm plus the rim's own)
  chamfer_deg: 45.0     # the lip's lead-in, from the insertion axis (assumed, a usual draft)
  mu: 0.3               # polycarbonate lens on an acetate rim (assumed; polymer pairs 0.2-0.4)
  thickness_mm: 2.0     # lens edge thickness (assumed; a minus lens edge is 2-4 mm)
# Break force from the lip, not from the paper: the frame's groove lip as a cantilever,
# F = sigma b h^2 / (6 L) (parts.lip_break_N) = 34.1 N. Strength: the low end of cellulose
# acetate's flexural strength (40-70 MPa, assumed from typical datasheets); the lip 0.8 mm
# thick, 1.0 mm long, loaded over 8 mm of rim at once (assumed). Per lens it is drawn
# x N(1, 0.12) (parts.BREAK_SD).
lip: {strength_MPa: 40.0, width_mm: 8.0, thickness_mm: 0.8, length_mm: 1.0}
break_N: null           # a value here (part.break_N=...) replaces the lip's derivation
modes: [[4100, 4.0, 1.0], [7300, 2.0, 0.7]]
