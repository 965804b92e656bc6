# The true snap onset from the simulator, seen delay_ms later (an ideal detector).
name: oracle
label: oracle
delay_ms: 20.0
tolerance_s: 0.3
gate: approach     # listen only in the final approach (paper, Discussion): phase3 | approach
gate_mm: 2.0       # ... from this far before the planned contact (the robot's own state + plan)
