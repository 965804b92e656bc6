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
encoder:
  resolution_rad: 1.5e-5   # 2*pi / 2^18 (assumed lower-resolution encoders)
  noise_rad: 1.0e-5        # assumed
  vel_cutoff_hz: 40.0      # heavier velocity filtering in the drive (assumed)
  vel_noise_rad_s: 1.2e-3  # assumed
torque_sensor:             # motor-current based torque estimate (assumed)
  noise_Nm: 0.3
  bias_Nm: 0.5
  cutoff_hz: 100.0
# motor/gear ripple (snapfit.sim.collect._drive): harmonic drives ripple at two lobes per
# wave-generator turn (Tuttle & Seering 1996: kinematic error at twice the input frequency),
# the input turning gear_ratio times per joint turn; amplitude a fraction of the transmitted
# torque (assumed 1 %) plus a floor (assumed)
drive:
  gear_ratio: [100, 100, 100, 100, 100, 100]   # assumed (harmonic drives of this size class: 50-160)
  ripple_lobes: 2
  ripple_frac: 0.01
  ripple_floor_Nm: 0.02
# the first elastic mode at the tool (snapfit.sim.sensors.StructuralMode): joint stiffness
# of a size-20 harmonic drive (datasheet order: K3 ~ 1.3e4 N*m/rad), over an assumed lever and
# effective mass at the tool: f = sqrt(k / L^2 / m) / 2 pi
structure:
  joint_stiffness_Nm_rad: 13000.0
  lever_m: 0.55
  m_eff_kg: 4.0
  zeta: 0.05              # assumed (bolted aluminium links with gear damping: 0.02-0.1)
