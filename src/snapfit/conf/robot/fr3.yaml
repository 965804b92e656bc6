# FR3-like 7-DoF arm (Franka Research 3), built in code by snapfit.sim.robots.
name: fr3
# Franka modified-DH (Craig) rows [a, d, alpha] per joint; published FR3 kinematics.
dh:
  - [0.0, 0.333, 0.0]
  - [0.0, 0.0, -1.5707963267948966]
  - [0.0, 0.316, 1.5707963267948966]
  - [0.0825, 0.0, 1.5707963267948966]
  - [-0.0825, 0.384, -1.5707963267948966]
  - [0.0, 0.0, 1.5707963267948966]
  - [0.088, 0.0, 1.5707963267948966]
flange_d: 0.107          # published: flange 0.107 m along joint 7's axis
# link masses [kg]: published dynamic identification of the Panda/FR3 (Gaz et al., RA-L 2019)
link_mass: [4.971, 0.647, 3.229, 3.588, 1.226, 1.667, 0.735]
link_radius: [0.060, 0.060, 0.055, 0.055, 0.050, 0.045, 0.040]   # assumed capsule radii [m]
# joint limits [rad]: FR3 datasheet
joint_range:
  - [-2.7437, 2.7437]
  - [-1.7837, 1.7837]
  - [-2.9007, 2.9007]
  - [-3.0421, -0.1518]
  - [-2.8065, 2.8065]
  - [0.5445, 4.5169]
  - [-3.0159, 3.0159]
torque_limit: [87, 87, 87, 87, 12, 12, 12]   # published [N*m]
# Back-drivable, low-friction joints (torque-controlled FR3). Values assumed, order of
# magnitude of the friction identified by Gaz et al. 2019 (Coulomb 0.1-0.6 N*m).
damping: [0.10, 0.10, 0.10, 0.10, 0.05, 0.05, 0.05]       # [N*m*s/rad], assumed
frictionloss: [0.25, 0.25, 0.25, 0.25, 0.10, 0.10, 0.10]  # [N*m], assumed
armature: [0.10, 0.10, 0.10, 0.10, 0.03, 0.03, 0.03]      # reflected rotor inertia [kg*m^2], assumed
# posture used as IK seed and null-space reference: Franka's "ready" pose
q_ready: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
# where the tool tip starts an insertion, in the base frame [m] (assumed bench layout)
tcp_ready: [0.45, 0.0, 0.30]
gripper:
  hand_mass: 0.73        # Franka Hand datasheet [kg]
  hand_length: 0.066     # flange -> load-cell mount [m], assumed
  loadcell_mass: 0.045   # Futek LLB300 + adapter plates [kg], assumed
  finger_mass: 0.02      # each, assumed
  tool_length: 0.058     # load-cell mount -> fingertip/part interface [m], assumed
# robot-side data-collection settings
# data-collection Cartesian impedance [N/m x3, N*m/rad x3]; D = 2 sqrt(K) (paper's alpha=2)
collect_stiffness: [2000.0, 2000.0, 2000.0, 30.0, 30.0, 30.0]
collision_force_N: 30.0  # operator's force guard for delicate parts (assumed; Franka allows 5-100 N)
# sensor models specific to this robot (see snapfit.sim.sensors)
# Calibrated to the authors' real logs (GitHub shr-eyas/bimanual_ws, see docs/calibration.md):
# "rest" = joint_log.csv rows t = 1750016736.5565-1750016739.1743 s (78 rows, ~29.4 Hz, both
# arms still: max |fr3_vel| 2.9e-3 rad/s, Heal position range <= 4 counts); noise values are
# 1 kHz sd and pass the 35 Hz anti-alias filter (x0.27) before the 100 Hz log.
encoder:
  resolution_rad: 1.0e-6   # calibrated: |dq| histogram at rest from bimanual_ws src/ds_control/data/joint_log.csv (6-decimal CSV: 25 % of non-zero steps are 1e-6; a 1.9e-6 lattice gives 7 %) -> step <= 1e-6, upper bound used
  noise_rad: 9.0e-6        # calibrated: median over joints of fr3_pos std at rest from bimanual_ws src/ds_control/data/joint_log.csv (2.5e-6 rad)
  vel_cutoff_hz: 120.0     # assumed; consistent: rest fr3_vel is white to 15 Hz (pooled P(5-15 Hz)/P(0.5-5 Hz) 2.38, white 2.15) from bimanual_ws src/ds_control/data/joint_log.csv
  vel_noise_rad_s: 3.3e-3  # calibrated: median over joints of fr3_vel std at rest from bimanual_ws src/ds_control/data/joint_log.csv (8.7e-4 rad/s)
torque_sensor:
  # calibrated: median rest fr3_effort std, joints 1-4 / 5-7, from bimanual_ws src/ds_control/data/joint_log.csv (0.025 / 0.014 N*m, rest rows above + t = 1750016681.8734-1750016682.2098)
  noise_Nm: [0.09, 0.09, 0.09, 0.09, 0.052, 0.052, 0.052]
  # calibrated: rms of tau_ext_hat_filtered at rest (dq_d = 0; header.seq 14012, 14271), joints 1-4 / 5-7, from bimanual_ws src/fr3_controllers/dynamic_box_lifting/data_for_ee_force/csv/franka_states_20250812_203440.csv (0.60 / 0.13 N*m; includes the controller's payload-model error: an upper bound)
  bias_Nm: [0.60, 0.60, 0.60, 0.60, 0.13, 0.13, 0.13]
  cutoff_hz: 300.0         # assumed (the ~30 Hz logs cannot see it)
  # calibrated: smallest spacing of fr3_effort levels at rest from bimanual_ws src/ds_control/data/joint_log.csv (0.0238 N*m joints 1-4, 0.0064 N*m joints 5-7)
  resolution_Nm: [0.0238, 0.0238, 0.0238, 0.0238, 0.0064, 0.0064, 0.0064]
# motor/gear ripple (snapfit.sim.collect._drive): harmonic drives ripple at two lobes per
# wave-generator turn (Tuttle & Seering 1996: kinematic error at twice the input frequency),
# the input turning gear_ratio times per joint turn; amplitude a fraction of the transmitted
# torque (assumed 1 %) plus a floor (assumed)
drive:
  gear_ratio: [100, 100, 100, 100, 100, 100, 100]   # assumed (harmonic drives of this size class: 50-160)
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
  lever_m: 0.5
  m_eff_kg: 2.5
  zeta: 0.05              # assumed (bolted aluminium links with gear damping: 0.02-0.1)
  link_side: true         # joint position and torque are sensed after the gear (Franka's
                          # link-side torque sensors; link-side position assumed): they see the mode
