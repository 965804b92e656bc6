# The world a synthetic trial is drawn from (snapfit.synth.scenario): a bench cell where one
# arm presses parts home with a parallel gripper, an operator or a script stops it, and a
# second arm works nearby. Rates are per minute of trial time. Every number is an assumption
# about that cell unless a source is named; none was tuned to a table.
name: bench_cell
timeline:                       # uniform [lo, hi] per trial
  pre_s: [0.2, 0.5]             # rest before the motion starts
  stop_delay_s: [0.05, 0.40]    # reaction before the stop: a script's check (~50 ms) to an
                                # operator's (simple reaction time ~0.2-0.3 s, Welford 1980)
  dwell_s: [0.5, 2.5]           # held pressed after the stop (a check, or the other arm
                                # working on the held part: seconds in the paper's bimanual task)
  release_s: [0.02, 0.06]       # grip force relaxes as the fingers open
  retract_pause_s: [0.1, 0.3]
  retract_mm: [15.0, 40.0]
  retract_speed_mm_s: [30.0, 100.0]
  post_s: [0.2, 0.5]
contact_tap: true               # the impact at first touch (SnapLaw: derived from mass/stiffness)
drive_nuisance: true            # motor/gear ripple + controller chatter (robot YAML `drive:`)
posture:
  tcp_offset_m: [0.05, 0.05, 0.03]    # +- uniform per axis: fixtures placed across the bench
  tilt_sd_rad: 0.05                   # insertion axis off vertical, ~3 deg sd per axis
static_ratio: [1.0, 2.0]        # static/kinetic friction of each part: stick-slip while pressing
f_peak_sd: 0.12                 # part-to-part latch force spread: +-0.05 mm on a ~0.3 mm
                                # undercut (moulding tolerance) -> ~17 % range, sd ~12 % (derived)
variants:                       # fraction of trials of each kind (the rest are nominal)
  aggressive_approach: 0.03
  command_change: 0.03
  stick_slip: 0.04
  short_stroke: 0.06            # stopped in the lead-in: contact, no snap
  already_seated: 0.05          # a part that is already in is pressed again: contact, no snap
short_stroke_depth_frac: [0.2, 0.9]   # where in lead-in + engagement the stroke ends
rates_per_min:                  # Poisson events over the whole trial
  bumps: 3                      # the second arm or a cable touching the hand
  gain_switches: 2              # the script changing impedance mid-motion
  regrips: 2                    # gripper re-tightening (Franka Hand grasp re-issued)
  clicks: 10                    # neighbour's gripper, parts dropped into a bin
  noise_bursts: 4               # the second arm's motors running
bump_N: [1.0, 8.0]
bump_ms: [5.0, 30.0]
bump_on_tool_frac: 0.5          # share of bumps that hit the fingers or the held part (below the
                                # load cell) rather than the hand housing
gain_factor: [0.5, 2.0]
regrip_factor: [0.6, 1.4]
click_amp: [0.002, 0.05]        # microphone units (the snap's modal excitation is ~0.02-0.2)
click_hz: [1500.0, 6000.0]
burst_s: [0.3, 1.5]
burst_gain: [0.5, 3.0]
