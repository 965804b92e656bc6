"""One loop trial with a checkpoint detector: its p and the holding arm's |qd| around the
snap, for the lens as it is and with a steep latch drop (what-if). Usage: ptrace.py CKPT"""

# ruff: noqa: E402, E501, B905, SIM115, SIM401  (a measurement script: imports after the
# hydra schema registration / monkeypatching, long report lines)

import sys

import numpy as np
from hydra import compose, initialize_config_module

from snapfit.schemas import register

register()
from snapfit.closedloop.config import trial_cfg
from snapfit.closedloop.trial import run_trial

for ov in ([], ["part.latches=[{start_mm:0.7,engage_mm:1.6,f_peak_N:11.0,drop_mm:0.1,shape:1.5}]"]):
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose(
            "closedloop",
            overrides=[
                "controller=impedance",
                "episode.settle_s=1.0",
                "detector=checkpoint",
                f"detector.path={sys.argv[1]}",
                *ov,
            ],
        )
    r = run_trial(trial_cfg(cfg), 0)
    m, ep = r.metrics, r.episode
    t = ep.t
    p = ep.series["p"]
    s = m["snap_s"]
    w = (t > s - 1.0) & (t < s + 1.0)
    pre = (t > m["t_phase3_s"]) & (t < m["onset_label_s"] - 0.2)
    print(
        ov,
        m["outcome"],
        f"drop {(s - m['onset_label_s']) * 1e3:.0f} ms, thr {m['detector_threshold']}, p max near snap {np.nanmax(p[w]):.3f} at {t[w][np.nanargmax(p[w])] - s:+.2f} s, p max before {np.nanmax(p[pre]):.3f}, detected {m['detected']} lat_onset {m['latency_onset_ms']}, F_max {m['F_max_N']:.1f}",
        flush=True,
    )
    qd = np.stack([ep.series[f"joint_vel_{j}"] for j in range(7)], 1)
    print(
        "  |qd| max near snap",
        np.abs(qd[w]).max(axis=0).round(5).tolist(),
        " before",
        np.abs(qd[pre]).max(axis=0).round(5).tolist(),
    )
