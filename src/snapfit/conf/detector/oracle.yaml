# The true snap onset from the simulator, seen delay_ms later (an ideal detector).
defaults:
  - _listen
  - _self_
name: oracle
label: oracle
delay_ms: 20.0
