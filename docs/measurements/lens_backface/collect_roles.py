"""Collection-world lens drop (label onset -> end of the drop) and F_max, trial 1, roles
insert and hold, at 20/50/100 mm/s."""

from snapfit.sim.collect import TrialSpec, simulate

for role in ("insert", "hold"):
    out = []
    for v in (20.0, 50.0, 100.0):
        _, f, _ = simulate(TrialSpec(trial_id=1, part="lens_frame", speed_mm_s=v, role=role))
        s, e = f["snap_times"], f["snap_through_end_times"]
        drop = round((e[0] - s[0]) * 1e3) if s and e else None
        out.append((v, f["outcome"], drop, round(f["f_max_N"], 2)))
    print(role, out)
