# Sensor-model parameters shared by every robot (robot-specific encoder/torque-sensor values
# live in conf/robot/<name>.yaml). Classes: snapfit.sim.sensors.
anti_alias: {order: 4, cutoff_hz: 35.0}   # logger decimation filter 1 kHz -> 100 Hz, assumed
load_cell:                # Futek LLB300 (10 lb) + amplifier
  noise_N: 0.02           # assumed (~0.05 % of 45 N full scale)
  cutoff_hz: 200.0        # amplifier bandwidth, assumed
  resolution_N: 0.001     # 16-bit ADC over +-45 N, derived
  range_N: 45.0           # LLB300 10 lb rating (datasheet: 44.5 N)
  offset_sd_N: 0.15       # zero left after taring at the start of a session (assumed: ~0.3 % of
                          # full scale; the datasheet's zero balance is +-1 % before taring)
  drift_sd_N_s: 0.002     # thermal zero drift as the wrist warms (assumed: datasheet zero
                          # shift ~0.01 %FS/degF times ~1 degF/min of motor heating ~ 0.1 mN/s;
                          # amplifier drift dominates, taken 20x that)
accelerometer:            # Analog Devices ADXL355
  noise_density_ug: 25.0  # datasheet: 25 ug/sqrt(Hz)
  bandwidth_hz: 250.0     # internal filter at ODR 1 kHz (datasheet: ODR/4)
  range_g: 8.0            # datasheet range setting +-8 g
  bias_mg: 25.0           # datasheet 0-g offset, +-25 mg
  lsb_ug: 15.6            # datasheet: 15.6 ug/LSB at +-8 g
microphone:
  fs: 16000               # waveform rate [Hz] (mic bandwidth 20-20k Hz; modes < 8 kHz)
  excite_gain: 0.02       # modal excitation per N of interface-force change (assumed units)
  friction_gain: 0.002    # sliding-friction noise per sqrt(W) (assumed)
  # hand_coupling: the hand housing's ring relative to the interface; gripper_motor_gain:
  # the Franka Hand's own motor while it opens/re-grips; click_coupling: structure-borne
  # clicks of the cell (a neighbour's gripper, a tool set down) reaching the mount (assumed)
  interface: {coupling: 1.0, motor_gain: 0.002, room_rms: 0.0003, hand_coupling: 0.05, gripper_motor_gain: 0.004, click_coupling: 0.6}   # paper: strong transients
  gripper: {coupling: 0.04, motor_gain: 0.01, room_rms: 0.0003, hand_coupling: 8.0, gripper_motor_gain: 0.03, click_coupling: 0.3}    # paper: weak/inconsistent
  # the hand housing (aluminium, ~0.7 kg): first plate/shell modes [Hz, decay ms, rel. amp],
  # assumed from its size (a ~0.1 m shell rings at 1-3 kHz)
  hand_modes: [[1300, 6.0, 1.0], [2900, 3.0, 0.6]]
fsr:                      # Interlink FSR-400-like pads
  tau_rise_ms: 15.0       # assumed
  tau_fall_ms: 60.0       # slower unloading (hysteresis), assumed
  gamma: 0.7              # power-law response after linear calibration, assumed
  full_scale_N: 20.0      # assumed
  adc_bits: 10            # Arduino-class ADC, assumed
  noise_N: 0.03           # assumed
  creep_per_s: 0.0        # linear creep replaced by drift_per_decade (datasheet form)
  drift_per_decade: 0.05  # Interlink FSR 400 datasheet: long-term drift < 5 % per log10(time)
  hysteresis: 0.10        # Interlink FSR 400 datasheet: hysteresis +10 % (R_F+ - R_F-)/R_F+
  grip_N: 6.0             # Franka Hand grasp force per pad during insertion, assumed
  axial_coupling: 0.25    # share of the axial load the pads feel as pressure, assumed
  pad_separation_m: 0.016 # pad spacing (from the gripper geometry)
# Per-trial draws of the couplings between the world and each sensor (sampled by
# snapfit.synth.scenario.draw_couplings into TrialSpec.nuisance; the ideal sensor set draws none)
couplings:
  load_cell:
    crosstalk_sd: 0.02      # axial<->shear crosstalk of a uniaxial cell + mounting (assumed 2 %)
    side_load_max: 0.03     # extraneous-load error: axial reads up to 3 % of the side load (assumed)
    cable_N_m: [0.0, 30.0]  # drag of the signal cable as the wrist moves [N/m], uniform (assumed)
    tool_mass_error_sd: 0.02  # tool-weight removal uses the nominal mass: 2 % error (assumed)
    cell_tilt_sd_rad: 0.009   # orientation used for the weight removal off by ~0.5 deg (assumed)
  accelerometer:
    tilt_sd_rad: 0.017      # mounting misorientation ~1 deg (assumed: a re-taped sensor)
  microphone:
    coupling_sd: 0.5        # log-sd of each mount's coupling (adhesive, pressure; assumed)
    room_gain_range: [0.5, 3.0]   # ambient level x nominal (quiet lab to busy cell; assumed)
  fsr:
    gain_sd: 0.06           # Interlink FSR 400 datasheet: part-to-part repeatability +-6 % (batch)
    area_sat_range_N: [6.0, 20.0]  # force at which the part's contact patch fills the active
                                   # area (uniform; assumed from part footprints)
    axial_coupling_range: [0.03, 0.30]  # how much of the axial load the grasp turns into pad
                                        # normal force (tilt/finger compliance; assumed)
    grasp_lever_sd: 0.3     # where the part sits between the pads (log-sd, assumed)
