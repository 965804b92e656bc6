# the floor (issue 21): one feature of the z-scored window, one threshold fit on train.
# Candidates, each the max over channels: peak-to-peak and the largest |first difference|;
# the one with the best train F1 is kept. See snapfit/models/threshold.py.
name: threshold
features: [ptp, max_diff]
