"""Two-mass model of the arms through the latch past its crest: growth rate and drop time."""

# ruff: noqa: E402, E501, B905, SIM115, SIM401  (a measurement script: imports after the
# hydra schema registration / monkeypatching, long report lines)

import numpy as np


def growth(m1, m2, c1, c2, cf, k1=2000.0, k2=2000.0, kn=9167.0):
    # x1 mate (arm 1), x2 part (arm 2, pad rigid); relative x = x2 - x1; latch force F(x) on
    # the part: -F on part, +F on mate, F = F0 - kn (x - xc) past the crest; friction -cf (x2'-x1')
    M = np.diag([m1, m2])
    K = np.array([[k1, 0], [0, k2]]) + kn * np.array(
        [[1, -1], [-1, 1]]
    )  # dF/dx negative -> -kn*(..) in -K
    K = np.array([[k1, 0], [0, k2]]) - kn * np.array([[1, -1], [-1, 1]])
    C = np.diag([c1, c2]) + cf * np.array([[1, -1], [-1, 1]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    ev = np.linalg.eigvals(A)
    return ev.real.max()


v0, drop = 0.083e-3, 0.9e-3
for lbl, args in [
    ("as now (rot free masses)", (6.9, 11.6, 92, 136, 254)),
    ("no friction damper", (6.9, 11.6, 92, 136, 0)),
    ("rot-locked masses, no friction damper", (15.6, 17.0, 92, 136, 0)),
    ("rot-locked masses, friction damper", (15.6, 17.0, 92, 136, 254)),
    ("no losses at all", (6.9, 11.6, 0, 0, 0)),
]:
    s = growth(*args)
    print(
        f"{lbl:40s} s = {s:6.1f}/s  tau {1e3 / s:5.0f} ms  ~time to drop from creep ln(drop s / v0)/s = {np.log(drop * s / v0) / s * 1e3:5.0f} ms"
    )
