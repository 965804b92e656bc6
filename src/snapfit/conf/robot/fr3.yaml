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
encoder:
  resolution_rad: 1.9e-6   # 2*pi / 2^21: FR3 absolute encoders are ~21 bit (assumed)
  noise_rad: 2.0e-6        # assumed
  vel_cutoff_hz: 120.0     # libfranka dq is lightly filtered; assumed first-order cutoff
  vel_noise_rad_s: 4.0e-4  # assumed
torque_sensor:
  noise_Nm: 0.03           # strain-gauge joint torque sensors, assumed
  bias_Nm: 0.05            # per-trial offset sd, assumed
  cutoff_hz: 300.0         # assumed
# motor/gear ripple (snapfit.sim.collect._drive): harmonic drives ripple at two lobes per
# wave-generator turn (Tuttle & Seering 1996: kinematic error at twice the input frequency),
# the input turning gear_ratio times per joint turn; amplitude a fraction of the transmitted
# torque (assumed 1 %) plus a floor (assumed)
drive:
  gear_ratio: [100, 100, 100, 100, 100, 100, 100]   # assumed (harmonic drives of this size class: 50-160)
  ripple_lobes: 2
  ripple_frac: 0.01
  ripple_floor_Nm: 0.02
# the first elastic mode at the tool (snapfit.sim.sensors.StructuralMode): joint stiffness
# of a size-20 harmonic drive (datasheet order: K3 ~ 1.3e4 N*m/rad), over an assumed lever and
# effective mass at the tool: f = sqrt(k / L^2 / m) / 2 pi
structure:
  joint_stiffness_Nm_rad: 13000.0
  lever_m: 0.5
  m_eff_kg: 2.5
  zeta: 0.05              # assumed (bolted aluminium links with gear damping: 0.02-0.1)
