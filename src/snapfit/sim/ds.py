"""Bimanual coordination via dynamical systems (paper, "Bimanual Coordination via DS").

Continuous-time pieces, exactly as the paper writes them:

* phase of arm i on a segment p^(a) -> p^(b):  z_i = ||p_i - p^(a)|| / ||p^(b) - p^(a)||  (eq. 1)
* reference on the segment:  gamma_i(z) = p^(a) + z (p^(b) - p^(a))                       (eq. 2)
* phase dynamics:  z_i' = g_i(z_i) + kappa g_c(z_i)                                       (eq. 3)
  g_i = -k1 (z_i - z_i^d) / (|z_i - z_i^d| + eps)^(1-eta),  g_c = -k2 (z_i - z^c) / (...)
* tracking:  p_i' = -alpha(E_i) e_i,  e_i = p_i - gamma_i(z_i),
  alpha(E) = alpha_min + (alpha_max - alpha_min) E / (E + delta)                          (eq. 6)

The planner (:class:`BimanualDS`) runs these at the DS rate the way the authors'
public controller does: each tick the phase is *measured* from the end-effector
position (eq. 1), advanced by one lookahead step of eq. 3, and the arm is
commanded towards gamma(z_new) with eq. 6. So the arm's speed emerges from
alpha * lookahead * g(z) * L, i.e. mm/s to a few cm/s, and the tracking error
stays at millimetres. The continuous-time dynamics (what the theorems are
about) are integrated by :func:`integrate_phases` / :func:`integrate_tracking`.

Keyframes p^(1..4) per arm and the three task phases follow "Experimental Setup":
phase 1 p1->p2 (coupled), phase 2 p2->p3 (coupled), phase 3 arm 1 holds
p^(4) = p^(3) (converging to that keyframe), arm 2 moves p3->p4
(kappa = 0). A phase ends when every
*active* arm has z_i > switch_z (0.99).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass  # not frozen: it is also the hydra schema of `ds.*`
class DSParams:
    """The authors' public defaults (DESIGN.md, issue 6)."""

    k1: float = 5.0
    k2: float = 10.0
    eta: float = 0.5
    eps: float = 1e-3
    alpha_min: float = 1.0
    alpha_max: float = 5.0
    delta: float = 1e-2  # m
    switch_z: float = 0.99
    rate_hz: float = 100.0  # DS tick rate (the planner runs at 100 Hz, like the detector)
    # One-step lookahead of the phase, the authors' internal integration step dt = 1/100 s.
    # The arm's phase speed is ~ alpha(E) * lookahead_s * g(z): with 0.01 s a segment takes
    # ~15-20 s whatever its length, and the lead (hence E) is ~ k1 * lookahead_s * length.
    lookahead_s: float = 0.01
    k_rot: float = 2.0  # orientation gain of the authors' twist (slerped orientation)

    def __post_init__(self) -> None:
        if not (self.k1 > 0 and self.k2 > 0 and self.eps > 0 and 0 < self.eta < 1):
            raise ValueError("DS needs k1, k2, eps > 0 and eta in (0, 1)")
        if not 0 < self.alpha_min < self.alpha_max or self.delta <= 0:
            raise ValueError("DS needs 0 < alpha_min < alpha_max and delta > 0")


def _ft(err: np.ndarray | float, k: float, p: DSParams) -> np.ndarray:
    """The finite-time term -k e / (|e| + eps)^(1 - eta) shared by g_i and g_c."""
    err = np.asarray(err, dtype=float)
    return -k * err / (np.abs(err) + p.eps) ** (1.0 - p.eta)


def g_self(z: np.ndarray | float, zd: np.ndarray | float, p: DSParams) -> np.ndarray:
    """g_i(z_i): each arm's pull towards its own setpoint."""
    return _ft(np.asarray(z, float) - zd, p.k1, p)


def g_couple(z: np.ndarray, p: DSParams) -> np.ndarray:
    """g_c(z_i): pull towards the average phase z^c of all arms."""
    z = np.asarray(z, float)
    return _ft(z - z.mean(), p.k2, p)


def phase_rate(z: np.ndarray, zd: np.ndarray | float, kappa: float, p: DSParams) -> np.ndarray:
    """z' = g_i(z) + kappa g_c(z) for all arms at once (eq. 3)."""
    return g_self(z, zd, p) + kappa * g_couple(z, p)


def adaptive_gain(err_norm: np.ndarray | float, p: DSParams) -> np.ndarray:
    """alpha(E) (eq. 6): strong correction far away, gentle near the path."""
    e = np.asarray(err_norm, float)
    return p.alpha_min + (p.alpha_max - p.alpha_min) * e / (e + p.delta)


def phase_of(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Measured phase on segment a->b (eq. 1), clipped to [0, 1]; a point segment is done."""
    length = float(np.linalg.norm(b - a))
    if length < 1e-9:
        return 1.0
    return float(np.clip(np.linalg.norm(x - a) / length, 0.0, 1.0))


def gamma(z: float, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Phase-indexed reference on the straight segment (eq. 2)."""
    return a + z * (b - a)


def slerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    """Quaternion slerp (wxyz), shortest arc."""
    q0 = q0 / np.linalg.norm(q0)
    q1 = q1 / np.linalg.norm(q1)
    d = float(np.dot(q0, q1))
    if d < 0.0:
        q1, d = -q1, -d
    if d > 0.9995:
        q = q0 + s * (q1 - q0)
        return q / np.linalg.norm(q)
    th = np.arccos(d)
    return (np.sin((1 - s) * th) * q0 + np.sin(s * th) * q1) / np.sin(th)


@dataclass
class DSCommand:
    """One DS tick's output for every arm."""

    phase: int  # task phase theta in {1, 2, 3}; 4 = finished
    kappa: float
    z: np.ndarray  # measured phases z_i (before the step)
    z_next: np.ndarray  # z_i advanced by one step of eq. 3
    target: np.ndarray  # gamma_i(z_next), [n_arms, 3]
    vel: np.ndarray  # commanded EE velocity -alpha(E) e, [n_arms, 3]
    quat: np.ndarray  # orientation reference, slerped with z_next, [n_arms, 4] wxyz
    err: np.ndarray  # tracking error E_i = ||p_i - gamma_i(z_next)||
    active: np.ndarray  # bool [n_arms]: arms that move in this phase
    switched: bool = False


@dataclass
class BimanualDS:
    """Three-phase pick / transport / insert planner over keyframes p^(1..4).

    ``keyframes[i]`` is a [4, 3] array for arm i (arm 0 holds, arm 1 inserts);
    ``quats[i]`` the matching [4, 4] wxyz orientations (held or slerped along).
    """

    keyframes: list[np.ndarray]
    quats: list[np.ndarray]
    params: DSParams = field(default_factory=DSParams)
    phase: int = 1
    stopped: np.ndarray | None = None  # arms whose motion is terminated (VIC trigger)

    def __post_init__(self) -> None:
        self.keyframes = [np.asarray(k, float).reshape(4, 3) for k in self.keyframes]
        self.quats = [np.asarray(q, float).reshape(4, 4) for q in self.quats]
        self.n = len(self.keyframes)
        if self.stopped is None:
            self.stopped = np.zeros(self.n, bool)

    @property
    def kappa(self) -> float:
        return 1.0 if self.phase in (1, 2) else 0.0

    def segment(self, i: int, phase: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        ph = self.phase if phase is None else phase
        j = min(ph, 3) - 1
        return self.keyframes[i][j], self.keyframes[i][j + 1]

    def active(self) -> np.ndarray:
        """Arms that move: both in phases 1-2; in phase 3 only those whose segment is not a
        point (arm 1 holds p^(4) = p^(3))."""
        act = np.ones(self.n, bool)
        if self.phase >= 3:
            for i in range(self.n):
                a, b = self.segment(i, 3)
                act[i] = np.linalg.norm(b - a) > 1e-9
        return act

    def stop(self, i: int) -> None:
        """Motion termination of arm i (the inserting arm on a snap detection)."""
        self.stopped[i] = True

    def _phase_arrays(self, phase: int) -> tuple[np.ndarray, ...]:
        """Segment starts, ends, lengths, orientation ends and active flags of a phase
        (cached: the planner runs at 100 Hz inside a 1 kHz simulation)."""
        cache = self.__dict__.setdefault("_cache", {})
        if phase not in cache:
            j = min(phase, 3) - 1
            a = np.array([k[j] for k in self.keyframes])
            b = np.array([k[j + 1] for k in self.keyframes])
            length = np.linalg.norm(b - a, axis=1)
            q0 = np.array([q[j] for q in self.quats])
            q1 = np.array([q[j + 1] for q in self.quats])
            same = np.all(np.isclose(q0, q1), axis=1)
            act = np.ones(self.n, bool) if phase < 3 else length > 1e-9
            cache[phase] = (a, b, length, q0, q1, same, act)
        return cache[phase]

    def measure(self, pos: np.ndarray, phase: int | None = None) -> np.ndarray:
        """Measured phases z_i of every arm on the current (or given) phase's segments."""
        a, _, length, *_ = self._phase_arrays(self.phase if phase is None else phase)
        dist = np.sqrt(((pos - a) ** 2).sum(axis=1))
        z = np.where(length > 1e-9, dist / np.maximum(length, 1e-12), 1.0)
        return np.clip(z, 0.0, 1.0)

    def step(self, pos: np.ndarray) -> DSCommand:
        """One DS tick from measured EE positions ``pos`` [n, 3].

        A holding arm (point segment p^(3) = p^(4)) follows eq. 6 towards its setpoint
        gamma_i = p^(4), like every arm: the switch at z > 0.99 leaves up to 1 % of its
        transport segment unfinished, which this closes. The command integrates the measured
        error into the impedance reference (that is what cancels the arm's steady
        reference-to-pose offset), so it would also wind up against the inserting arm's
        push: the caller terminates it with :meth:`stop` before contact.
        """
        p = self.params
        pos = np.asarray(pos, float)
        z = self.measure(pos)
        act = self._phase_arrays(self.phase)[6]
        switched = False
        if self.phase <= 3 and np.all(z[act] > p.switch_z):
            self.phase += 1
            switched = True
            if self.phase <= 3:
                z = self.measure(pos)
                act = self._phase_arrays(self.phase)[6]
        if self.phase > 3:  # done: motion complete, every arm holds its reference
            tgt = np.array([k[3] for k in self.keyframes])
            quat = np.array([q[3] for q in self.quats])
            e = np.sqrt(((pos - tgt) ** 2).sum(axis=1))
            return DSCommand(4, 0.0, z, z.copy(), tgt, np.zeros_like(pos), quat, e, act, switched)
        a, b, _, q0, q1, same, _ = self._phase_arrays(self.phase)
        dz = phase_rate(z, 1.0, self.kappa, p)
        z_next = np.clip(z + dz * p.lookahead_s, 0.0, 1.0)
        # Inactive and stopped arms hold: their phase does not advance.
        hold = ~act | self.stopped
        z_next[hold] = z[hold]
        tgt = a + z_next[:, None] * (b - a)  # gamma_i(z_next), eq. 2
        quat = q0.copy()
        for i in np.flatnonzero(~same):
            quat[i] = slerp(q0[i], q1[i], float(z_next[i]))
        err_vec = pos - tgt
        e = np.sqrt((err_vec**2).sum(axis=1))
        vel = -adaptive_gain(e, p)[:, None] * err_vec
        # A stopped arm is terminated (its reference freezes); a holding arm's phase stays
        # at 1 but it still converges to gamma_i = p^(4) (see the docstring).
        vel[self.stopped] = 0.0
        return DSCommand(self.phase, self.kappa, z, z_next, tgt, vel, quat, e, act, switched)


def integrate_phases(
    z0: np.ndarray, zd: np.ndarray | float, kappa: float, p: DSParams, t_end: float, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """Integrate eq. 3 in continuous time (classic RK4) — used by the theorem tests and
    the DS figure; returns (t [N], z [N, n])."""
    n_steps = int(round(t_end / dt))
    z = np.asarray(z0, float).copy()
    out = np.empty((n_steps + 1, z.size))
    out[0] = z

    def f(x: np.ndarray) -> np.ndarray:
        return phase_rate(x, zd, kappa, p)

    for k in range(n_steps):
        k1 = f(z)
        k2 = f(z + 0.5 * dt * k1)
        k3 = f(z + 0.5 * dt * k2)
        k4 = f(z + dt * k3)
        z = z + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[k + 1] = z
    return np.arange(n_steps + 1) * dt, out


def integrate_tracking(
    p0: np.ndarray,
    z_of_t: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    p: DSParams,
    dt: float,
) -> np.ndarray:
    """Integrate p' = -alpha(E) (p - gamma(z(t))) for a given phase trajectory (Theorem 2);
    returns the error norms E(t)."""
    x = np.asarray(p0, float).copy()
    errs = np.empty(len(z_of_t))
    for k, z in enumerate(z_of_t):
        e = x - gamma(float(z), a, b)
        en = float(np.linalg.norm(e))
        errs[k] = en
        x = x - dt * float(adaptive_gain(en, p)) * e
    return errs
