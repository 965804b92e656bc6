"""Table of the measure.py log through the drop."""

# ruff: noqa: E402, E501, B905, SIM115, SIM401  (a measurement script: imports after the
# hydra schema registration / monkeypatching, long report lines)

import json
import sys

import numpy as np

D = json.load(open(sys.argv[1] if len(sys.argv) > 1 else "loop_snap_rec.json"))
rec = D["rec"]
m = D["metrics"]
t = np.array([r["t"] for r in rec])
t0, t1 = m["onset_label_s"], m["snap_s"]
print("onset", t0, "snap", t1, "drop ms", (t1 - t0) * 1e3)
keys = [
    "x",
    "v",
    "f",
    "f_latch",
    "f_fric",
    "dry_N",
    "coulomb",
    "damping",
    "pad_q",
    "pad_k_force",
    "pad_c_force",
    "damper_act_force",
    "f_ctl_z",
    "ctl_ff",
    "v_ee",
    "v_mate",
    "ee_u",
    "ref_u",
]
sel = (t > t0 - 0.3) & (t < t1 + 0.05)
idx = np.where(sel)[0]
step = max(1, len(idx) // 30)
print(" ".join(f"{k[:9]:>9}" for k in ["t"] + keys))
for i in idx[::step]:
    r = rec[i]
    vals = [r["t"] - t0] + [r.get(k, np.nan) for k in keys]
    sc = {"x": 1e3, "v": 1e3, "pad_q": 1e3, "v_ee": 1e3, "v_mate": 1e3, "ee_u": 1e3, "ref_u": 1e3}
    out = [f"{(vals[0]) * 1e3:9.1f}"]
    for k, vv in zip(keys, vals[1:]):
        out.append(f"{vv * sc.get(k, 1):9.3f}")
    print(" ".join(out))
