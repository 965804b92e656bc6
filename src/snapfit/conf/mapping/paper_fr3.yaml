# The paper's recording setup (Kumar et al., Sec. III-B): a Franka Research 3
# through franka_ros2, a Futek LLB300 load cell, an ADXL355 accelerometer, two
# contact microphones and FSR pads in the fingers. Topic names are those a
# franka_ros2 + sensor-node setup publishes by default; edit them (or copy this
# file and pass mapping=FILE) for your lab. Field expressions: see
# snapfit/dataset/mapping.py. Units must already be SI (scale: converts).
name: paper_fr3
robot: fr3
part: unknown          # set per run: `snapfit ingest ... part=usb_c`, or a sidecar table column

streams:
  joints:
    topic: /joint_states                  # franka_ros2 joint_state_broadcaster, 1 kHz
    type: sensor_msgs/msg/JointState
    stamp: header
    clock_offset_s: 0.0                   # the robot clock is the reference
    joint_names: [fr3_joint1, fr3_joint2, fr3_joint3, fr3_joint4, fr3_joint5, fr3_joint6, fr3_joint7]
    joint_fields: {position: joint_pos, velocity: joint_vel, effort: joint_effort}
  load_cell:
    # The LLB300 is uniaxial; the paper mounted it twice (shear, then axial).
    # A WrenchStamped publisher puts the reading on one force axis per mounting.
    topic: /load_cell/wrench
    type: geometry_msgs/msg/WrenchStamped
    stamp: header
    clock_offset_s: 0.0
    channels:
      load_axial: wrench.force.z          # insertion axis
      load_shear: wrench.force.x          # lateral; use norm(wrench.force.x, wrench.force.y) for magnitude
  imu:
    topic: /imu/data                      # ADXL355 (+-8 g) as sensor_msgs/Imu, gravity included
    type: sensor_msgs/msg/Imu
    stamp: header
    clock_offset_s: 0.0
    channels:
      acc_x: linear_acceleration.x
      acc_y: linear_acceleration.y
      acc_z: linear_acceleration.z
  microphones:
    # 100 Hz log-RMS envelopes (dB) computed by the audio node; raw audio is not ingested.
    topic: /contact_mic/envelope
    type: std_msgs/msg/Float32MultiArray
    stamp: log                            # Float32MultiArray has no header
    clock_offset_s: 0.0
    channels:
      mic_interface: data[0]
      mic_gripper: data[1]
  tactile:
    topic: /tactile/fsr                   # FSR pads in the fingers, newtons after calibration
    type: std_msgs/msg/Float32MultiArray
    stamp: log
    clock_offset_s: 0.0
    channels:
      tactile_0: data[0]
      tactile_1: data[1]

# Snap labels: each rising edge (false -> true) of this Bool topic is one onset.
labels:
  topic: /snap
  type: std_msgs/msg/Bool
  field: data
  source: manual                          # a person pressed the button / foot pedal
  clock_offset_s: 0.0

# Trial markers for split.by=topic: true while a trial runs (also written by `snapfit export`).
trials:
  topic: /snapfit/trial
  type: std_msgs/msg/Bool
  field: data
