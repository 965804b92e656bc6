# Two-way wire-to-wire connector with a secondary lock (assumed design after common
# automotive housings): a primary lock arm on the top face catches first; a secondary lock
# on the bottom face (a position-assurance latch, pushed home by the same stroke) catches
# only once the primary is past, so the two engage in sequence by geometry. Both are 1-D
# latch laws at their own places (at_mm; snapfit/sim/latches.py): a tilt shifts them apart
# further and can leave the secondary unseated (partial 1/2).
name: connector_secondary_lock
taxonomy: {action: push_until_barrier, force_sensitivity: medium, overshoot_propensity: low, geometry: cantilever}
mass_kg: 0.006          # PA66 plug housing with two terminals and wire stubs (assumed)
mate_mass_kg: 0.010     # the mating header (assumed)
# Primary lock arm: b = 4, h = 1.5, l = 8 mm, undercut 1.0 mm, lead angle 30 deg (assumed).
# PA66 conditioned (50 % RH) E = 1.7 GPa (datasheets: 1.5-2.0 GPa). P = 3 E I y / l^3,
# I = 1.125 mm^4 -> 11.2 N; strain 1.5 h y / l^2 = 3.5 % (PA conditioned allows ~6 %,
# Bayer snap-fit guide). mu = 0.3 (PA on PA, assumed) -> W = P (mu + tan a)/(1 - mu tan a)
# = 11.9 N; engage 1.0 / tan 30 = 1.73 mm; drop 0.4 mm (tip radius, assumed). It starts
# after the housing's 1.0 mm lead-in.
# Secondary lock: b = 3, h = 1.0, l = 5 mm, undercut 0.5 mm, 30 deg: I = 0.25 mm^4, P = 5.1 N,
# W = 5.4 N, engage 0.87 mm, drop 0.3 mm; its catch sits 0.3 mm behind the primary's
# snap-through end (1.0 + 1.73 + 0.4 + 0.3 = 3.43 mm, the design's sequencing, assumed).
# beam: each lock arm's cantilever (its spring-back click, snapfit/sim/beamclick.py): the
# dimensions above, PA66 E = 1.7 GPa, rho = 1140 kg/m^3 (PA66 datasheets: 1.13-1.15 g/cm^3),
# loss factor 0.06 (as the housing modes). Derived: primary k = 11.2 kN/m, P = 11.2 N,
# E_s = 5.6 mJ, f1 = 4.62 kHz, tau = 1.15 ms; secondary k = 10.2 kN/m, P = 5.1 N,
# E_s = 1.28 mJ, f1 = 7.89 kHz (below the 16 kHz waveform's 8 kHz Nyquist), tau = 0.67 ms.
latches:
  - {name: primary, at_mm: [0.0, 6.0], start_mm: 1.0, engage_mm: 1.73, f_peak_N: 11.9, drop_mm: 0.4, shape: 1.0, beam: {b_mm: 4.0, h_mm: 1.5, l_mm: 8.0, y_mm: 1.0, E_GPa: 1.7, rho_kg_m3: 1140.0, eta: 0.06}}
  - {name: secondary, at_mm: [0.0, -6.0], start_mm: 3.43, engage_mm: 0.87, f_peak_N: 5.4, drop_mm: 0.3, shape: 1.0, beam: {b_mm: 3.0, h_mm: 1.0, l_mm: 5.0, y_mm: 0.5, E_GPa: 1.7, rho_kg_m3: 1140.0, eta: 0.06}}
# two 0.64 mm terminals sliding onto their tabs (~1.5 N each, typical 0.64-system insertion
# forces 1-3 N, assumed) plus the housing walls
friction: {coulomb_N: 3.0, viscous_Ns_m: 8.0, static_ratio: 1.0}
# the housing bottoms 0.2 mm behind the secondary's catch: 3.43 + 0.87 + 0.3 + 0.2 = 4.8 mm;
# the faces meet at the two lock faces (the seat shared by them). Seat damping as the
# other plastic parts, c = 0.8 sqrt(2.5 k) (assumed)
end: {type: barrier, at_mm: 4.8, stiffness_N_m: 8.0e4, damping_Ns_m: 360.0}
seat_mm: 4.7
capture_mm: 1.2         # the header's lead-in plus plug float in the grasp (assumed, as usb_c)
chamfer_stiffness_N_m: 8000.0   # as usb_c (assumed)
break_N: 75.0           # USCAR-2's mating-force limit (75 N) taken as the damage force (assumed)
# Housing modes: a 20 mm PA66 box wall (1.2 mm) as a clamped plate: ~3-6 kHz (assumed from
# the usb_c/marker parts' range); decay 1 / (pi f eta), eta = 0.06 (PA66 damping, assumed).
modes: [[3600, 1.5, 1.0], [6100, 0.9, 0.4]]
