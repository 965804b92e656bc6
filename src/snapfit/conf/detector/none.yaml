# No detector: VIC never triggers (it stays a fixed impedance).
name: none
label: none
