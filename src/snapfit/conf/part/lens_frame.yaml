# Lens pressed into an eyewear frame groove: push without barrier — after the snap the lens
# can travel on (overshoot) until the frame's far rim stops it softly.
name: lens_frame
taxonomy: {action: push_without_barrier, force_sensitivity: high, overshoot_propensity: high, geometry: annular}
mass_kg: 0.012
mate_mass_kg: 0.025
# the latch starts where the lip's chamfer (the lead-in, geometry below) ends: 0.7 mm.
# The rise (engage 1.6 mm, 11 N, shape 1.5) is as before, not re-derived. Past the peak the
# frame's groove lip follows the lens's V-bevel (snapfit/sim/backface.py), not a linear drop:
#   front_deg = back_deg = 32.5: a symmetric V-bevel of 115 deg included angle, each face at
#     90 - 115/2 from the insertion axis (assumed: the V-groove of an edger's bevel finishing
#     wheel, of the order 110-120 deg; the middle taken; no datasheet value at hand)
#   lip_radius_mm = 0.2: the lip's edge radius (assumed: a tumbled/polished acetate edge
#     rounded to a quarter of the 0.8 mm lip thickness, lip block below; it cannot exceed 0.4)
# Derived (mu = geometry.mu = 0.3, friction angle 16.7 deg):
#   lip force at the apex P = f_peak / tan(32.5 + 16.7 deg) = 9.50 N
#   crest (the lip's edge rolling over the apex) r (sin a + sin a') = 0.215 mm: the drop_mm
#     (was 0.9, no derivation); the force goes 11.0 N -> -2.69 N over it (initial negative
#     stiffness P / (cos^2(a + rho) r cos a) = 132 kN/m, mean 64 kN/m; was 12.2 kN/m)
#   pull-in -P tan(a' - rho) = -2.69 N at the crest's end, falling linearly (the lip's
#     deflection on a flat face) to 0 at the seat: 0.785 mm of pull-in (pull_mm), so the lip
#     overlaps the bevel by 0.785 tan(32.5) = 0.50 mm -- within the 0.64 mm bevel height a
#     115 deg V across the 2.0 mm edge (geometry.thickness_mm) has. (A flat front face at
#     32.5 deg would climb that overlap in 0.785 mm, not the rise's 1.6 mm: the rise's length
#     and shape are not this bevel's, left as they were; only the law past the peak is.)
latches:
  - {start_mm: 0.7, engage_mm: 1.6, f_peak_N: 11.0, shape: 1.5, front_deg: 32.5, back_deg: 32.5, lip_radius_mm: 0.2}
friction: {coulomb_N: 1.0, viscous_Ns_m: 4.0, static_ratio: 1.0}
end: {type: none, at_mm: 4.0, stiffness_N_m: 6000.0, damping_Ns_m: 100.0}   # soft far rim, assumed
# seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass (plastic
# impacts are lossy; restitution ~0.3), c = 0.8 sqrt(2.5 k); assumed
seat_mm: 3.3            # nominal rest: lens bevel in the groove (lead-in + 2.6 mm, as before);
                        # the back face's pull-in ends here (the lip at rest on the bevel);
                        # the far rim (end.at_mm 4.0) lies 0.7 mm past it, the overshoot room;
                        # the loop's arm 2 is still commanded to seat + layout.overtravel_mm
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
# Grasp pads (snapfit/sim/pad.py): the gripper pinches the lens by its edge between two
# elastomer fingertip pads, so the insertion shears them: k = n G A / t, G = E / (2 (1 + nu)).
#   E: a Shore 60A fingertip elastomer (assumed hardness), E = 3.6 MPa from Gent's relation
#      E = 0.0981 (56 + 7.62336 S) / (0.137505 (254 - 2.54 S)) MPa (Gent 1958, Trans. IRI 34:46)
#   nu = 0.5 (rubber is near incompressible), loss factor 0.15 (assumed: polyurethane/silicone
#      elastomers at room temperature, 10-1000 Hz, tan delta ~0.1-0.2)
#   A: the lens edge (2.0 mm thick, geometry.thickness_mm) pressed into a pad t = 2 mm thick
#      (assumed) by a 10 N grip (assumed: two pads at mu ~0.8 must carry the ~15 N insertion
#      force); as a Winkler layer the R = 20 mm edge sinks delta = a^2 / (2R) over a half-length
#      a = (3 F R t / (2 E L))^(1/3) = 4.37 mm (delta 0.48 mm): A = 2 a L = 17.5 mm^2 per pad
#   -> k = 2 x 1.2 MPa x 17.5 mm^2 / 2 mm = 21.0 kN/m (the latch's negative stiffness over the
#      crest's mean is 64 kN/m, sim/backface.py); damping eta sqrt(k m) = 2.4 N s/m on the 12 g lens
pad: {E_MPa: 3.6, poisson: 0.5, loss_factor: 0.15, contact_mm2: 17.5, thickness_mm: 2.0, n_pads: 2}
