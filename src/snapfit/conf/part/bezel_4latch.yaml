# Four-latch display bezel (assumed design): a PC/ABS bezel 80 x 50 mm with four cantilever
# hooks at the middle of its sides, pressed onto the housing. The long sides' hooks meet
# their ribs first: the short sides' ribs sit 0.4 mm lower (the housing's stepped wall,
# assumed), so engagement is staggered by geometry even when the bezel comes in level; a
# tilt adds its own order (snapfit/sim/latches.py).
name: bezel_4latch
taxonomy: {action: push_until_barrier, force_sensitivity: medium, overshoot_propensity: low, geometry: cantilever}
mass_kg: 0.010          # 80 x 50 mm frame, 1.2 mm wall, PC/ABS 1.15 g/cm^3 (assumed)
mate_mass_kg: 0.060     # the display housing (assumed)
# Hook (all four alike): b = 5 mm, h = 0.8 mm, l = 7 mm, undercut y = 0.7 mm, lead angle
# 30 deg (assumed design). PC/ABS E = 2.4 GPa (datasheets, e.g. Bayblend T65: 2.3-2.5 GPa).
# P = 3 E I y / l^3, I = b h^3 / 12 = 0.213 mm^4 -> P = 3.1 N; strain 1.5 h y / l^2 = 1.7 %.
# W = P (mu + tan a) / (1 - mu tan a), mu = 0.5 (Bayer snap-fit guide) -> f_peak 4.7 N;
# engage y / tan a = 1.21 mm; shape 1 (linear beam). Drop: 0.3 mm tip radius (assumed).
# beam: each hook's cantilever (its spring-back click, snapfit/sim/beamclick.py): the
# dimensions above, PC/ABS E = 2.4 GPa, rho = 1150 kg/m^3 (as mass_kg), loss factor 0.05
# (as the frame modes). Derived: k = 4.48 kN/m, P = 3.1 N, E_s = 1.10 mJ; f1 = 3.81 kHz,
# tau = 1.67 ms.
latches:
  - {name: hook_top, at_mm: [0.0, 24.0], start_mm: 0.5, engage_mm: 1.21, f_peak_N: 4.7, drop_mm: 0.3, shape: 1.0, beam: {b_mm: 5.0, h_mm: 0.8, l_mm: 7.0, y_mm: 0.7, E_GPa: 2.4, rho_kg_m3: 1150.0, eta: 0.05}}
  - {name: hook_bottom, at_mm: [0.0, -24.0], start_mm: 0.5, engage_mm: 1.21, f_peak_N: 4.7, drop_mm: 0.3, shape: 1.0, beam: {b_mm: 5.0, h_mm: 0.8, l_mm: 7.0, y_mm: 0.7, E_GPa: 2.4, rho_kg_m3: 1150.0, eta: 0.05}}
  - {name: hook_left, at_mm: [-39.0, 0.0], start_mm: 0.9, engage_mm: 1.21, f_peak_N: 4.7, drop_mm: 0.3, shape: 1.0, beam: {b_mm: 5.0, h_mm: 0.8, l_mm: 7.0, y_mm: 0.7, E_GPa: 2.4, rho_kg_m3: 1150.0, eta: 0.05}}
  - {name: hook_right, at_mm: [39.0, 0.0], start_mm: 0.9, engage_mm: 1.21, f_peak_N: 4.7, drop_mm: 0.3, shape: 1.0, beam: {b_mm: 5.0, h_mm: 0.8, l_mm: 7.0, y_mm: 0.7, E_GPa: 2.4, rho_kg_m3: 1150.0, eta: 0.05}}
friction: {coulomb_N: 1.2, viscous_Ns_m: 6.0, static_ratio: 1.0}   # four walls sliding, assumed
# Rim on the housing 0.2 mm behind the deeper catches (hook play, assumed):
# 0.9 + 1.21 + 0.3 + 0.2 = 2.61 mm, shared by the hook points. Seat damping as the other
# plastic parts: c = 0.8 sqrt(2.5 k) (assumed)
end: {type: barrier, at_mm: 2.61, stiffness_N_m: 8.0e4, damping_Ns_m: 360.0}
seat_mm: 2.51
capture_mm: 1.0         # bezel lip chamfer plus play (assumed)
chamfer_stiffness_N_m: 4000.0   # as the other chamfered plastic parts (assumed)
break_N: 60.0           # the frame's corner cracks (assumed, as the custom parts)
# Frame modes: the 80 mm long side as a free-free beam bending across the bezel's plane
# (wall 1.2 mm x 4 mm deep: I = 1.2 * 4^3 / 12 = 6.4 mm^4, A = 4.8 mm^2):
# f1 = 4.73^2 / (2 pi L^2) sqrt(E I / rho A) = 928 Hz, f2 = (7.853 / 4.73)^2 f1 = 2560 Hz
# (derived). Decay tau = 1 / (pi f eta), eta = 0.05 (assumed) -> 6.9 and 2.5 ms.
# Amplitudes assumed.
modes: [[928, 6.9, 1.0], [2560, 2.5, 0.5]]
