"""Event-triggered variable impedance (paper, "Event-Triggered Impedance Modulation").

At the first detection t_s the insertion-axis stiffness of the holding arm
leaves K0 and damping follows D = alpha sqrt(K). Two schedules:

* ``intended`` (default) — what the text says ("a smooth, first-order decay from
  K0 to Kf"): K(t) = Kf + (K0 - Kf) e^{-lambda (t - t_s)};
* ``printed`` — the paper's eq. (8) as typeset: K(t) = K0 + (Kf - K0) e^{-lambda (t - t_s)},
  which jumps to Kf at t_s and climbs back to K0 (DESIGN.md "Published facts").

Lateral axes keep K0 throughout ("axis-selective").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SCHEDULES = ("intended", "printed")


@dataclass  # not frozen: it is also the hydra schema of `vic.*`
class VICParams:
    """Paper values (Experimental Setup): K0 = 2000 N/m, Kf = 100 N/m, lambda = 10/s, alpha = 2."""

    k0: float = 2000.0
    kf: float = 100.0
    lam: float = 10.0
    alpha: float = 2.0
    schedule: str = "intended"

    def __post_init__(self) -> None:
        if self.schedule not in SCHEDULES:
            raise ValueError(f"vic.schedule must be one of {SCHEDULES}, got {self.schedule!r}")
        if min(self.k0, self.kf, self.lam, self.alpha) <= 0:
            raise ValueError("VIC needs K0, Kf, lambda, alpha > 0")


def stiffness(t: np.ndarray | float, t_s: float | None, p: VICParams) -> np.ndarray:
    """Insertion-axis K(t); ``t_s=None`` (no detection yet) keeps K0."""
    t = np.asarray(t, float)
    if t_s is None:
        return np.full_like(t, p.k0)
    decay = np.exp(-p.lam * np.clip(t - t_s, 0.0, None))
    start, end = (p.k0, p.kf) if p.schedule == "intended" else (p.kf, p.k0)
    k = end + (start - end) * decay
    return np.where(t < t_s, p.k0, k)


def damping(k: np.ndarray | float, alpha: float) -> np.ndarray:
    """D = alpha sqrt(K) (eq. 9); alpha = 2 is the critical-damping convention for unit mass."""
    return alpha * np.sqrt(np.asarray(k, float))


class StiffnessSchedule:
    """Run-time K(t) for the controller: call :meth:`trigger` once at t_s, then :meth:`at`."""

    def __init__(self, p: VICParams) -> None:
        self.p = p
        self.t_s: float | None = None

    def trigger(self, t: float) -> None:
        if self.t_s is None:  # only the *first* detection counts
            self.t_s = t

    def at(self, t: float) -> tuple[float, float]:
        """(K, D) on the insertion axis at time t."""
        if self.t_s is None or t < self.t_s:
            k = self.p.k0
        else:
            dec = math.exp(-self.p.lam * (t - self.t_s))
            if self.p.schedule == "intended":
                k = self.p.kf + (self.p.k0 - self.p.kf) * dec
            else:
                k = self.p.k0 + (self.p.kf - self.p.k0) * dec
        return k, self.p.alpha * math.sqrt(k)


def plot_schedules(path: Path, p: VICParams, t_s: float = 0.2, t_end: float = 1.0) -> Path:
    """PNG of K(t) and D(t) for both schedules (the printed-vs-intended difference)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.linspace(0.0, t_end, 1001)
    fig, (ax_k, ax_d) = plt.subplots(2, 1, figsize=(6.4, 5.2), sharex=True)
    for sched, style in (("intended", "-"), ("printed", "--")):
        q = VICParams(p.k0, p.kf, p.lam, p.alpha, sched)
        k = stiffness(t, t_s, q)
        ax_k.plot(t, k, style, lw=2, label=f"{sched}")
        ax_d.plot(t, damping(k, q.alpha), style, lw=2, label=f"{sched}")
    for ax in (ax_k, ax_d):
        ax.axvline(t_s, color="k", lw=0.8, ls=":")
        ax.grid(alpha=0.3)
    ax_k.set_ylabel("K insertion axis (N/m)")
    ax_d.set_ylabel("D = alpha sqrt(K) (N s/m)")
    ax_d.set_xlabel("time (s); dotted: first detection t_s")
    ax_k.set_title(
        f"VIC schedule: K0={p.k0:g}, Kf={p.kf:g} N/m, lambda={p.lam:g}/s\n"
        "intended Kf+(K0-Kf)e^{-l(t-ts)} vs printed K0+(Kf-K0)e^{-l(t-ts)}",
        fontsize=9,
    )
    ax_k.legend()
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.partial.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)
    return path
