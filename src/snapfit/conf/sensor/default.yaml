# Sensor-model parameters shared by every robot (robot-specific encoder/torque-sensor values
# live in conf/robot/<name>.yaml). Classes: snapfit.sim.sensors.
anti_alias: {order: 4, cutoff_hz: 35.0}   # logger decimation filter 1 kHz -> 100 Hz, assumed
load_cell:                # Futek LLB300 (10 lb) + amplifier
  noise_N: 0.02           # assumed (~0.05 % of 45 N full scale)
  cutoff_hz: 200.0        # amplifier bandwidth, assumed
  resolution_N: 0.001     # 16-bit ADC over +-45 N, derived
  range_N: 45.0           # LLB300 10 lb rating (datasheet: 44.5 N)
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
  interface: {coupling: 1.0, motor_gain: 0.002, room_rms: 0.0003}   # paper: strong transients
  gripper: {coupling: 0.04, motor_gain: 0.01, room_rms: 0.0003}    # paper: weak/inconsistent
fsr:                      # Interlink FSR-400-like pads
  tau_rise_ms: 15.0       # assumed
  tau_fall_ms: 60.0       # slower unloading (hysteresis), assumed
  gamma: 0.7              # power-law response after linear calibration, assumed
  full_scale_N: 20.0      # assumed
  adc_bits: 10            # Arduino-class ADC, assumed
  noise_N: 0.03           # assumed
  creep_per_s: 0.02       # assumed
  grip_N: 6.0             # Franka Hand grasp force per pad during insertion, assumed
  axial_coupling: 0.25    # share of the axial load the pads feel as pressure, assumed
  pad_separation_m: 0.016 # pad spacing (from the gripper geometry)
