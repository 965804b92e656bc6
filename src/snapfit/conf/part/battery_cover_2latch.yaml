# Two-latch battery cover (assumed design): an ABS cover 58 x 30 x 1.5 mm over a 2xAA
# compartment, closed by two cantilever hooks on its short ends, pressed straight in.
# Each hook is a 1-D latch law at its own place on the part (at_mm, part frame): a tilted
# approach puts them at different depths, so they engage in sequence, and a stiff hold can
# leave the high one unseated (outcome partial; snapfit/sim/latches.py).
name: battery_cover_2latch
taxonomy: {action: push_until_barrier, force_sensitivity: medium, overshoot_propensity: low, geometry: cantilever}
mass_kg: 0.004          # 58 x 30 x 1.5 mm ABS (1.05 g/cm^3) = 2.7 g + hooks and ribs (assumed)
mate_mass_kg: 0.030     # the device housing around the compartment (assumed)
# Hook (both alike): b = 4 mm wide, h = 1.0 mm thick, l = 6 mm long, undercut y = 0.6 mm,
# lead angle 30 deg (assumed design). ABS E = 2.3 GPa (datasheets: 2.0-2.6 GPa).
# Deflection force P = 3 E I y / l^3, I = b h^3 / 12 = 0.333 mm^4 -> P = 6.4 N; strain
# 1.5 h y / l^2 = 2.5 % (inside ABS's one-time limit, Bayer "Snap-Fit Joints for Plastics").
# Mating force W = P (mu + tan a) / (1 - mu tan a), mu = 0.5 (ABS on ABS, same guide)
# -> f_peak 9.7 N; engage travel along the axis y / tan a = 1.04 mm; linear beam on a
# straight ramp: shape 1. Drop: the hook tip's 0.3 mm radius behind the peak (assumed).
# The hooks start after the cover edge's 0.5 mm lead-in chamfer (assumed).
# beam: each hook's cantilever (its spring-back click, snapfit/sim/beamclick.py): the
# dimensions above, ABS E = 2.3 GPa, rho = 1050 kg/m^3 (as mass_kg), loss factor 0.05 (as
# the plate modes). Derived: k = 3EI/l^3 = 10.6 kN/m, P = k y = 6.4 N, E_s = 1/2 k y^2 =
# 1.92 mJ; f1 = 1.875^2/(2 pi l^2) sqrt(EI/rho A) = 6.64 kHz, tau = 1/(pi f1 eta) = 0.96 ms.
latches:
  - {name: hook_left, at_mm: [-26.0, 0.0], start_mm: 0.5, engage_mm: 1.04, f_peak_N: 9.7, drop_mm: 0.3, shape: 1.0, beam: {b_mm: 4.0, h_mm: 1.0, l_mm: 6.0, y_mm: 0.6, E_GPa: 2.3, rho_kg_m3: 1050.0, eta: 0.05}}
  - {name: hook_right, at_mm: [26.0, 0.0], start_mm: 0.5, engage_mm: 1.04, f_peak_N: 9.7, drop_mm: 0.3, shape: 1.0, beam: {b_mm: 4.0, h_mm: 1.0, l_mm: 6.0, y_mm: 0.6, E_GPa: 2.3, rho_kg_m3: 1050.0, eta: 0.05}}
friction: {coulomb_N: 0.8, viscous_Ns_m: 4.0, static_ratio: 1.0}   # cover sides in the opening, assumed
# The cover's rim lands on the compartment ledge 0.2 mm behind the catches (axial play of
# the hooks, assumed): 0.5 + 1.04 + 0.3 + 0.2 = 2.04 mm; the seat is shared by the hook
# points. Seat damping: contact damping ratio ~0.4 on the arm's ~2.5 kg effective mass,
# c = 0.8 sqrt(2.5 k) (as the other plastic parts; assumed)
end: {type: barrier, at_mm: 2.04, stiffness_N_m: 8.0e4, damping_Ns_m: 360.0}
seat_mm: 1.94           # seated: both hooks passed and the centre within 0.1 mm of the ledge
capture_mm: 1.0         # the edge chamfer (0.5 mm at 45 deg) plus the opening's 0.5 mm play (assumed)
chamfer_stiffness_N_m: 4000.0   # as the other chamfered plastic parts (assumed)
break_N: 60.0           # the 1.5 mm ABS plate cracks under a central push (assumed, as the custom parts)
# Plate modes: simply supported ABS plate 58 x 30 x 1.5 mm, D = E h^3 / 12 (1 - nu^2) =
# 0.74 N m (nu 0.35), f_mn = pi/2 (m^2/a^2 + n^2/b^2) sqrt(D / rho h): f11 = 1520 Hz,
# f21 = 2480 Hz (derived). Decay tau = 1 / (pi f eta), eta = 0.05 (ABS plus the clamped
# joints, assumed) -> 4.2 and 2.6 ms. Relative amplitudes assumed.
modes: [[1520, 4.2, 1.0], [2480, 2.6, 0.5]]
