"""Collection-world lens drop and F_max (insert role) at 20/50/100 mm/s; label as argv[1]."""

# ruff: noqa: E402, E501, B905, SIM115, SIM401  (a measurement script: imports after the
# hydra schema registration / monkeypatching, long report lines)

import sys

from snapfit.sim.collect import TrialSpec, simulate

for tid in (1, 2, 3):
    for sp in (20.0, 50.0, 100.0):
        log, facts, w = simulate(TrialSpec(trial_id=tid, part="lens_frame", speed_mm_s=sp))
        s, e = facts["snap_times"], facts["snap_through_end_times"]
        drop = round((e[0] - s[0]) * 1e3) if s and e else None
        print(
            f"{sys.argv[1]} trial {tid} {sp:5.0f} mm/s: {facts['outcome'] if 'outcome' in facts else ''} drop {drop} ms F_max {facts['f_max_N']:.2f} N",
            flush=True,
        )
