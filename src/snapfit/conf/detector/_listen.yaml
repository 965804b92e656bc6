# When and how long every detector listens (included by each detector option; not one itself).
tolerance_s: 0.3   # a detection later than onset + this is a miss
gate: approach     # listen only in the final approach (paper, Discussion): phase3 | approach
gate_mm: 2.0       # ... from this far before the planned contact (the robot's own state + plan)
