# No detector: VIC never triggers (it stays a fixed impedance).
defaults:
  - _listen
  - _self_
name: none
label: none
