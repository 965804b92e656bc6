"""The paper's Theorems 1 and 2, checked numerically on the DS code the planner uses."""

from __future__ import annotations

import numpy as np
import pytest

from snapfit.sim.ds import (
    BimanualDS,
    DSParams,
    adaptive_gain,
    g_couple,
    g_self,
    integrate_phases,
    integrate_tracking,
    phase_of,
)

P = DSParams()  # the authors' defaults: k1=5, k2=10, eta=0.5, eps=1e-3


def lyapunov(e: np.ndarray, p: DSParams) -> np.ndarray:
    """V_i of Appendix A."""
    return ((np.abs(e) + p.eps) ** p.eta - p.eps**p.eta) / p.eta


def test_defaults_are_the_authors() -> None:
    assert (P.k1, P.k2, P.eta, P.eps) == (5.0, 10.0, 0.5, 1e-3)
    assert (P.alpha_min, P.alpha_max, P.delta, P.switch_z) == (1.0, 5.0, 1e-2, 0.99)


@pytest.mark.parametrize("zd", [0.0, 0.37, 1.0])
def test_theorem1a_decoupled_converges_from_any_start(zd: float) -> None:
    rng = np.random.default_rng(1)
    z0 = rng.uniform(-2.0, 3.0, size=16)  # any start, even outside [0, 1]
    _, z = integrate_phases(z0, zd, kappa=0.0, p=P, t_end=3.0, dt=1e-3)
    assert np.max(np.abs(z[-1] - zd)) < 1e-6
    v = lyapunov(z - zd, P)
    assert np.all(np.diff(v, axis=0) <= 1e-12)  # V_i never increases
    # Finite-time flavour: far from the setpoint the rate is ~ k1 |e|^eta, not k1 |e|.
    assert abs(g_self(1.0, 0.0, P)) == pytest.approx(P.k1 * 1.0 / (1.0 + P.eps) ** 0.5)


def test_theorem1b_coupled_consensus() -> None:
    rng = np.random.default_rng(2)
    for _ in range(5):
        z0 = rng.uniform(-1.0, 2.0, size=2)
        zd = float(rng.uniform(0, 1))
        t, z = integrate_phases(z0, zd, kappa=1.0, p=P, t_end=3.0, dt=1e-3)
        spread = np.abs(z - z.mean(axis=1, keepdims=True)).max(axis=1)
        assert spread[-1] < 1e-6 and np.max(np.abs(z[-1] - zd)) < 1e-6
        # Coupling synchronises: the phases agree sooner than without it.
        _, z_free = integrate_phases(z0, zd, kappa=0.0, p=P, t_end=3.0, dt=1e-3)
        k = int(0.05 / 1e-3)
        spread_free = np.abs(z_free[k] - z_free[k].mean())
        assert spread[k] < spread_free.max()
    # For two arms g_c is antisymmetric (it cannot move the mean) and vanishes at agreement.
    z = np.array([0.2, 0.9])
    assert abs(g_couple(z, P).sum()) < 1e-12
    assert np.all(np.abs(g_couple(np.full(3, 0.4), P)) < 1e-12)


def test_theorem2_tracking_error_vanishes_as_phase_settles() -> None:
    a, b = np.array([0.1, -0.2, 0.3]), np.array([0.4, 0.1, 0.25])
    L = float(np.linalg.norm(b - a))  # Lipschitz constant of gamma
    dt = 1e-3
    t, z = integrate_phases(np.array([0.0, 0.3]), 1.0, kappa=1.0, p=P, t_end=8.0, dt=dt)
    zdot = np.gradient(z[:, 0], dt)
    p0 = a + np.array([0.05, -0.08, 0.02])  # start 10 cm off the path
    err = integrate_tracking(p0, z[:, 0], a, b, P, dt)
    assert err[0] > 0.09 and err[-1] < 1e-5
    # Appendix B's bound: E^2 <= E0^2 e^{-alpha_min t} + (L/alpha_min)^2 sup_{s<=t} zdot^2.
    sup = np.maximum.accumulate(zdot**2)
    bound = err[0] ** 2 * np.exp(-P.alpha_min * t) + (L / P.alpha_min) ** 2 * sup
    assert np.all(err**2 <= bound * (1 + 1e-3) + 1e-12)
    assert adaptive_gain(0.0, P) == P.alpha_min and adaptive_gain(1e9, P) == pytest.approx(5.0)


def test_planner_runs_three_phases_with_mm_tracking() -> None:
    """Kinematic arms (p' = command) through pick, transport, insert."""
    k0 = np.array([[0.3, 0.0, 0.5], [0.35, 0.0, 0.3], [0.5, 0.0, 0.35], [0.5, 0.0, 0.35]])
    k1 = np.array([[0.9, 0.1, 0.5], [0.8, 0.0, 0.3], [0.6, 0.0, 0.35], [0.56, 0.0, 0.35]])
    q = np.tile([1.0, 0, 0, 0], (4, 1))
    ds = BimanualDS([k0, k1], [q, q], P)
    pos = np.stack([k0[0], k1[0]]) + 1e-4
    seen, errs, sync = [], [], []
    for _ in range(20000):
        cmd = ds.step(pos)
        if not seen or seen[-1] != cmd.phase:
            seen.append(cmd.phase)
        if cmd.phase == 4:
            break
        errs.append(cmd.err.copy())
        if cmd.phase in (1, 2):
            sync.append(abs(cmd.z[0] - cmd.z[1]))
            assert cmd.kappa == 1.0
        else:
            assert cmd.kappa == 0.0 and not cmd.active[0]  # arm 1 holds in phase 3
        pos = pos + cmd.vel / P.rate_hz
    assert seen == [1, 2, 3, 4]
    assert np.linalg.norm(pos[1] - k1[3]) < 0.01 * np.linalg.norm(k1[3] - k1[2]) + 1e-4
    # E is the one-step lookahead lead, at most (k1 + k2) * lookahead * segment length (~1 cm here),
    # and a few millimetres on average.
    seg = max(np.linalg.norm(np.diff(k, axis=0), axis=1).max() for k in (k0, k1))
    assert np.max(errs) < (P.k1 + P.k2) * P.lookahead_s * seg
    assert np.mean(errs) < 0.006
    assert np.mean(sync) < 0.05  # coupled phases stay together although segments differ
    assert phase_of(k1[1], k1[0], k1[1]) == 1.0 and phase_of(k0[2], k0[2], k0[3]) == 1.0


def test_holding_arm_converges_to_its_keyframe_until_stopped() -> None:
    """Phase 3: the switch at z > 0.99 leaves arm 1 short of p1^(3); its setpoint is the
    keyframe p1^(3) = p1^(4) and it converges there (eq. 6); once stopped it holds."""
    k0 = np.array([[0.3, 0.0, 0.5], [0.35, 0.0, 0.3], [0.5, 0.0, 0.35], [0.5, 0.0, 0.35]])
    k1 = np.array([[0.9, 0.1, 0.5], [0.8, 0.0, 0.3], [0.6, 0.0, 0.35], [0.56, 0.0, 0.35]])
    q = np.tile([1.0, 0, 0, 0], (4, 1))
    ds = BimanualDS([k0, k1], [q, q], P)
    ds.phase = 3
    short = k0[1] + 0.991 * (k0[2] - k0[1])  # ~1.5 mm short of p1^(3), like at the switch
    pos = np.stack([short, k1[2]])
    for _ in range(1000):  # 10 s, kinematic arms
        cmd = ds.step(pos)
        assert not cmd.active[0] and cmd.z_next[0] == 1.0
        pos = pos + cmd.vel / P.rate_hz
    assert np.linalg.norm(short - k0[3]) > 1e-3
    assert np.linalg.norm(pos[0] - k0[3]) < 1e-5
    ds.stop(0)  # terminated: no command, whatever pushes it
    assert np.all(ds.step(pos + [0.002, 0.0, 0.0]).vel[0] == 0.0)
