"""Figures of closed-loop jobs: contact force at the snap, F_max vs overtravel, DS tracking."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

from snapfit.closedloop.episode import Episode
from snapfit.closedloop.trial import ALIGN_T
from snapfit.dataset.atomic import save_figure_atomic
from snapfit.sim.parts import PartSpec
from snapfit.sim.vic import VICParams, damping, stiffness


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_forces(
    path: Path, groups: list[tuple[str, np.ndarray, np.ndarray, float]], ncols: int = 3
) -> None:
    """Contact force in the insertion phase, aligned at the snap-through, one panel per job
    (title, traces [trials, len(ALIGN_T)], snapped [trials] bool, break force). Trials that
    never snapped (jam, fracture, halt) are drawn grey, aligned at their episode's end."""
    plt = _plt()
    ncols = min(ncols, len(groups))
    nrows = -(-len(groups) // ncols)
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(4.4 * ncols, 3.3 * nrows), sharey=True, squeeze=False
    )
    for ax in axes.ravel()[len(groups) :]:
        ax.set_visible(False)
    for ax, (title, traces, snapped, brk) in zip(axes.ravel(), groups, strict=False):
        for tr, ok in zip(traces, snapped, strict=True):
            if ok:
                ax.plot(ALIGN_T, tr, lw=0.8, alpha=0.7)
            else:
                ax.plot(ALIGN_T, tr, lw=0.8, color="0.6", ls="--")
        good = traces[snapped] if snapped.any() else traces[:0]
        if len(good) and np.isfinite(good).any():
            with warnings.catch_warnings():  # all-NaN columns: no trial there
                warnings.simplefilter("ignore")
                mean = np.nanmean(good, axis=0)
            ax.plot(ALIGN_T, mean, "k", lw=1.5, label="mean (snapped)")
        ax.axhline(brk, color="r", ls="--", lw=1, label="break force")
        ax.axvline(0, color="k", ls=":", lw=0.8)
        n_ok = int(snapped.sum())
        ax.set_title(f"{title}: {n_ok}/{len(snapped)} snapped", fontsize=9)
        ax.set_xlabel("time from snap-through (s)")
        fin = np.isfinite(traces)
        if fin.any():
            cols = np.flatnonzero(fin.any(axis=0))
            ax.set_xlim(max(ALIGN_T[cols[0]], -6.0), ALIGN_T[cols[-1]])
        ax.grid(alpha=0.3)
    for r in range(nrows):
        axes[r][0].set_ylabel("contact force (N)")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    save_figure_atomic(fig, path)


AXIS_LABELS = {
    "misalignment_sd_mm": "perception error: lateral sd per axis (mm)",
    "k_trans": "translational stiffness of both arms, k_trans (N/m)",
}


def _jam_reasons(s: dict[str, Any]) -> dict[str, int]:
    """A job's jams by cause (older summaries without causes: all as "jam")."""
    if "jam_reasons" in s:
        return s["jam_reasons"]
    return {"jam": s["outcomes"]["jam"]} if s["outcomes"].get("jam") else {}


def _pool(ss: list[dict[str, Any]]) -> dict[str, Any]:
    """Jobs at one sweep point (its seeds) as one: success and jams over all their trials,
    F_max's mean and sd over all their trials, the worst chamfer force."""
    n = sum(s["trials"] for s in ss)
    m = sum(s["trials"] * s["F_max_mean_N"] for s in ss) / n
    var = sum(s["trials"] * (s["F_max_std_N"] ** 2 + (s["F_max_mean_N"] - m) ** 2) for s in ss)
    jams: dict[str, int] = {}
    for s in ss:
        for k, v in _jam_reasons(s).items():
            jams[k] = jams.get(k, 0) + v
    return {
        "trials": n,
        "success_pct": 100 * sum(s["successes"] for s in ss) / n,
        "seed_success_pct": [100 * s["successes"] / s["trials"] for s in ss],
        "F_max": (m, float(np.sqrt(var / n))),
        "jam_pct": {k: 100 * v / n for k, v in jams.items()},
        "F_chamfer": max(s.get("F_chamfer_max_N", np.nan) for s in ss),
    }


def plot_success_vs(path: Path, summaries: list[dict[str, Any]], key: str) -> None:
    """Success rate, F_max, jams by cause and the chamfer force against a swept config
    value, one line per scheme, the seeds at each point pooled (small marks: each seed's
    success) (the perception-error and stiffness sweeps of issue 14)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
    schemes: dict[str, dict[float, list[dict[str, Any]]]] = {}
    for s in summaries:
        name = f"{s['controller']} / {s['detector']}"
        schemes.setdefault(name, {}).setdefault(s[key], []).append(s)
    guard = summaries[0].get("guard_N")
    causes = sorted({k for s in summaries for k in _jam_reasons(s)})
    styles = dict(zip(causes, ("-", "--", ":", "-."), strict=False))
    for name, points in sorted(schemes.items()):
        x = sorted(points)
        pooled = [_pool(points[v]) for v in x]
        line = axes[0].plot(x, [p["success_pct"] for p in pooled], marker="o", label=name)[0]
        for v, p in zip(x, pooled, strict=True):
            axes[0].plot([v] * len(p["seed_success_pct"]), p["seed_success_pct"], ".",
                         color=line.get_color(), alpha=0.4)  # fmt: skip
        axes[1].errorbar(
            x, [p["F_max"][0] for p in pooled], yerr=[p["F_max"][1] for p in pooled],
            marker="o", capsize=3, color=line.get_color(),
        )  # fmt: skip
        for cause in causes:
            axes[2].plot(
                x, [p["jam_pct"].get(cause, 0.0) for p in pooled], marker="o",
                ls=styles.get(cause, "-"), color=line.get_color(), label=f"{name}: {cause}",
            )  # fmt: skip
        axes[3].plot(x, [p["F_chamfer"] for p in pooled], marker="o", color=line.get_color())
    if guard:
        for ax in axes[1], axes[3]:
            ax.axhline(guard, color="r", ls="--", lw=1, label="force guard")
        axes[3].legend(fontsize=7)
    groups = [ss for pts in schemes.values() for ss in pts.values()]  # jobs per point
    n = sorted({len(ss) for ss in groups})  # seeds per point
    trials = sorted({sum(s["trials"] for s in ss) for ss in groups})
    labels = ("success (%)", "F_max (N), mean +- sd", "jams (% of trials), by cause",
              "peak force on the chamfer (N)")  # fmt: skip
    for ax, yl in zip(axes, labels, strict=True):
        ax.set_xlabel(AXIS_LABELS.get(key, key))
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-5, 105)
    axes[2].set_ylim(-5, 105)
    axes[0].legend(fontsize=7)
    axes[2].legend(fontsize=7)
    seeds = f" ({'/'.join(map(str, n))} seeds pooled)" if max(n) > 1 else ""
    axes[0].set_title(
        f"{summaries[0]['part']}, {'/'.join(map(str, trials))} trials per point{seeds}",
        fontsize=9,
    )
    if key == "k_trans":
        ticks = sorted({s[key] for s in summaries})
        for ax in axes:
            ax.set_xscale("log")
            ax.minorticks_off()
            ax.set_xticks(ticks, [f"{v:g}" for v in ticks])
    fig.tight_layout()
    save_figure_atomic(fig, path)


def plot_overtravel(path: Path, summaries: list[dict[str, Any]], part: PartSpec) -> None:
    """F_max against the commanded overtravel, one line per scheme: where the push after the
    snap (not the latch) sets the peak, and whether VIC's stop-and-soften lowers it."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    schemes: dict[str, list[dict[str, Any]]] = {}
    for s in summaries:
        name = f"{s['controller']} / {s['detector']}"
        name += f" ({s['vic_schedule']})" if s["controller"] == "vic" else ""
        schemes.setdefault(name, []).append(s)
    for name, ss in sorted(schemes.items()):
        ss = sorted(ss, key=lambda s: s["overtravel_mm"])
        x = [s["overtravel_mm"] for s in ss]
        m = np.array([s["F_max_mean_N"] for s in ss])
        sd = np.array([s["F_max_std_N"] for s in ss])
        line = a1.errorbar(x, m, yerr=sd, marker="o", capsize=3, label=name)[0]
        post = [s["F_post_snap_mean_N"] for s in ss]
        a1.plot(x, post, ls=":", color=line.get_color(), lw=1)
        a2.plot(x, [100 * s["successes"] / s["trials"] for s in ss], marker="o", label=name)
    a1.axhline(
        max(la.f_peak_N for la in part.latches),
        color="0.4",
        ls="--",
        lw=1,
        label="nominal latch peak",
    )
    a1.axhline(part.break_N, color="r", ls="--", lw=1, label="break force")
    a1.set_xlabel("commanded overtravel beyond the seat (mm)")
    a1.set_ylabel("F_max (N); dotted: after the snap")
    a2.set_xlabel("commanded overtravel beyond the seat (mm)")
    a2.set_ylabel("success (%)")
    a2.set_ylim(-5, 105)
    a1.legend(fontsize=7)
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    a1.set_title(f"{part.name}: peak contact force", fontsize=9)
    a2.set_title("success rate", fontsize=9)
    fig.tight_layout()
    save_figure_atomic(fig, path)


def plot_ds(path: Path, ep: Episode) -> None:
    """Normalised tracking error and phase progress per arm, phases shaded (paper's DS fig)."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    t = ep.t
    ph = ep.series["phase"]
    shades = {1: 0.93, 2: 0.82, 3: 0.68}
    for ax in (a1, a2):
        for k, g in shades.items():
            sel = ph == k
            if sel.any():
                ax.axvspan(t[sel][0], t[sel][-1], color=str(g), zorder=0)
    arms = (("FR3-like (holds)", "tab:red", "-"), ("Heal-like (inserts)", "tab:blue", "--"))
    for i, (name, col, ls) in enumerate(arms):
        a1.plot(t, ep.series[f"err_norm_{i + 1}"], color=col, ls=ls, label=name)
        a2.plot(t, ep.phases[:, i], color=col, ls=ls, label=name)
    a1.set_ylabel("normalised error E_i / L")
    a2.set_ylabel("phase z_i")
    a2.set_xlabel("time (s); shaded: phase 1 / 2 / 3")
    a1.legend(fontsize=8)
    a1.set_title(f"DS coordination ({ep.meta['controller']}, trial {ep.meta['trial']})", fontsize=9)
    fig.tight_layout()
    save_figure_atomic(fig, path)


def plot_schedules(path: Path, p: VICParams, t_s: float = 0.2, t_end: float = 1.0) -> Path:
    """PNG of K(t) and D(t) for both schedules (the printed-vs-intended difference)."""
    plt = _plt()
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
    return save_figure_atomic(fig, Path(path))
