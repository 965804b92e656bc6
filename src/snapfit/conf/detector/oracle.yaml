# The true snap onset from the simulator, seen delay_ms later (an ideal detector).
name: oracle
label: oracle
delay_ms: 20.0
tolerance_s: 0.3
