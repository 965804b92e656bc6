# Heal-like 6-DoF cobot (Addverb Heal), anthropomorphic 6R with a spherical wrist.
name: heal
# Chain from the public URDF's offsets: shoulder at 0.346 m, upper arm 0.305 m, forearm 0.368 m,
# tool 0.0975 m. Axes: z, y, y, z (forearm roll), y (wrist pitch), z (tool roll).
chain:
  - {pos: [0.0, 0.0, 0.0],   axis: [0, 0, 1]}
  - {pos: [0.0, 0.0, 0.346], axis: [0, 1, 0]}
  - {pos: [0.0, 0.0, 0.305], axis: [0, 1, 0]}
  - {pos: [0.0, 0.0, 0.0],   axis: [0, 0, 1]}
  - {pos: [0.0, 0.0, 0.368], axis: [0, 1, 0]}
  - {pos: [0.0, 0.0, 0.0],   axis: [0, 0, 1]}
flange_d: 0.0975         # public URDF tool offset [m]
link_mass: [7.92, 1.24, 5.57, 1.90, 1.78, 0.50]   # public URDF (last link assumed) [kg]
link_radius: [0.075, 0.070, 0.060, 0.055, 0.050, 0.045]   # assumed [m]
joint_range:             # assumed (+-175 deg; elbow one-sided like most cobots)
  - [-3.05, 3.05]
  - [-3.05, 3.05]
  - [-3.05, 3.05]
  - [-3.05, 3.05]
  - [-3.05, 3.05]
  - [-3.05, 3.05]
torque_limit: [150, 150, 150, 80, 80, 80]   # published [N*m]
# Harmonic-drive cobot without joint-torque feedback in the loop: markedly higher friction
# and reflected inertia than the FR3 (assumed values, the paper's Heal table shows weaker
# velocity transients).
damping: [3.0, 3.0, 3.0, 1.5, 1.5, 1.5]         # [N*m*s/rad], assumed
frictionloss: [1.2, 1.2, 1.2, 0.6, 0.6, 0.6] # [N*m], assumed
armature: [0.8, 0.8, 0.8, 0.3, 0.3, 0.3]        # [kg*m^2], assumed (gear ratio ~100)
# Without joint-torque feedback its controller cancels the joint friction by a model-based
# feed-forward on the reference joint velocity (snapfit.sim.impedance): this fraction of the
# Coulomb + viscous model above (assumed: a friction identification good to ~10 %, the order
# reported for cobot friction models, e.g. Gaz et al. 2019 for the FR3's)
friction_comp: 0.9
q_ready: [0.0, 0.5, 1.6, 0.0, 1.0, 0.0]         # IK seed, tool pointing down (assumed)
tcp_ready: [0.45, 0.0, 0.30]
gripper:
  hand_mass: 0.73
  hand_length: 0.066
  loadcell_mass: 0.045
  finger_mass: 0.02
  tool_length: 0.058
# data-collection Cartesian impedance [N/m x3, N*m/rad x3]; D = 2 sqrt(K) (paper's alpha=2)
collect_stiffness: [4000.0, 4000.0, 4000.0, 60.0, 60.0, 60.0]
collision_force_N: 30.0  # operator's force guard for delicate parts (assumed; Franka allows 5-100 N)
# Calibrated to the authors' real logs (GitHub shr-eyas/bimanual_ws, see docs/calibration.md):
# "rest" = joint_log.csv rows t = 1750016736.5565-1750016739.1743 s (78 rows, ~29.4 Hz, both
# arms still); noise values are 1 kHz sd and pass the 35 Hz anti-alias filter (x0.27). The
# Heal reports integer encoder counts of 2*pi/2^19 rad, in position and (counts/s) velocity.
encoder:
  resolution_rad: 1.1984e-5  # calibrated: heal_pos steps at rest from bimanual_ws src/ds_control/data/joint_log.csv (every step a multiple of 1.198e-5 rad = 2*pi/2^19)
  quantise_reading: true     # calibrated: heal_pos readings lie on that lattice in bimanual_ws src/ds_control/data/joint_log.csv
  noise_rad: 2.8e-5          # calibrated: median over joints of heal_pos std at rest from bimanual_ws src/ds_control/data/joint_log.csv (8.4e-6 rad = 0.7 count)
  vel_cutoff_hz: 40.0        # assumed; consistent: rest heal_vel is white to 15 Hz (pooled P(5-15 Hz)/P(0.5-5 Hz) 1.99) from bimanual_ws src/ds_control/data/joint_log.csv
  vel_noise_rad_s: 4.4e-4    # calibrated: median heal_vel std at rest (0.91e-4 rad/s) with the deadband below, from bimanual_ws src/ds_control/data/joint_log.csv
  vel_deadband_rad_s: 1.6e-4 # calibrated: median fraction of heal_vel == 0 at rest from bimanual_ws src/ds_control/data/joint_log.csv (0.83)
  vel_resolution_rad_s: 1.1984e-5  # calibrated: non-zero heal_vel at rest are integer multiples of 1.198e-5 rad/s in bimanual_ws src/ds_control/data/joint_log.csv
torque_sensor:             # motor-current based torque estimate
  # calibrated: heal_effort std at rest from bimanual_ws src/ds_control/data/joint_log.csv (0.186 0.336 0.263 0.024 0.026 0.026 N*m): a continuous sd of 0.59 level spacing on every joint once the step^2/12 of the quantiser is removed, i.e. 2.2 x resolution_Nm at 1 kHz
  noise_Nm: [0.66, 1.25, 0.99, 0.079, 0.079, 0.079]
  bias_Nm: 1.15            # calibrated: heal_effort5 (tool roll, ~no gravity load) at rest from bimanual_ws src/ds_control/data/joint_log.csv (1.13 N*m t = 1750016681.87-1750016682.21, 1.17 N*m at the end rest); one joint: order of magnitude
  cutoff_hz: 100.0         # assumed (the ~30 Hz logs cannot see it)
  # calibrated: spacing of heal_effort levels at rest from bimanual_ws src/ds_control/data/joint_log.csv (modal |diff| 0.2995, 0.569, 0.449, 0.0359 x3 N*m)
  resolution_Nm: [0.2995, 0.569, 0.4492, 0.0359, 0.0359, 0.0359]
# motor/gear ripple (snapfit.sim.collect._drive): harmonic drives ripple at two lobes per
# wave-generator turn (Tuttle & Seering 1996: kinematic error at twice the input frequency),
# the input turning gear_ratio times per joint turn; amplitude a fraction of the transmitted
# torque (assumed 1 %) plus a floor (assumed)
drive:
  gear_ratio: [100, 100, 100, 100, 100, 100]   # assumed (harmonic drives of this size class: 50-160)
  ripple_lobes: 2
  ripple_frac: 0.01
  ripple_floor_Nm: 0.02
  # noise of the controller's own 1 kHz velocity estimate (before the logger's filtering);
  # assumed, bounded by the real rest position std (test_calibration passes with drive on)
  chatter_vel_noise_rad_s: 1.0e-4
# the first elastic mode at the tool (snapfit.sim.sensors.StructuralMode): joint stiffness
# of a size-20 harmonic drive (datasheet order: K3 ~ 1.3e4 N*m/rad), over an assumed lever and
# effective mass at the tool: f = sqrt(k / L^2 / m) / 2 pi
structure:
  joint_stiffness_Nm_rad: 13000.0
  lever_m: 0.55
  m_eff_kg: 4.0
  zeta: 0.05              # assumed (bolted aluminium links with gear damping: 0.02-0.1)
  link_side: false        # motor-side encoders and current-based torque (no joint torque
                          # sensors): the gear's elastic deflection is invisible to them (assumed)
