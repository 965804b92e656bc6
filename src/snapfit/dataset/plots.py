"""``snapfit plot path=DATASET [out=DIR]``: PNG grids of snap signatures.

* ``snap_signatures.png`` — like the paper's Fig. "Snap signatures noted on the most
  prominent joints": per part, the joint-velocity traces of the ``n_joints`` joints with the
  largest transient around the snap (one successful trial per part), snap marked.
* ``modalities_trial_<id>.png`` — one panel per modality for one trial, snap marked.

Works on any snapfit/1 dataset with snap labels (synthetic or ingested).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from snapfit.dataset.atomic import save_figure_atomic
from snapfit.dataset.layout import dataset_arg
from snapfit.dataset.reader import open_dataset
from snapfit.dataset.schema import MODALITIES
from snapfit.errors import SnapfitError


def _save(fig, path: Path) -> Path:
    return save_figure_atomic(fig, path, metadata={"Software": None})


def _first_success(ds, part: str | None = None):
    df = ds.trials
    df = df[(df.outcome == "success") & (df.snap_times.map(len) > 0)]
    if part is not None:
        df = df[df.part == part]
    if df.empty:
        return None
    nominal = df[df.variant == "nominal"]
    df = nominal if not nominal.empty else df
    fr3 = df[df.robot == "fr3"]
    return int((fr3 if not fr3.empty else df).trial_id.iloc[0])


def snap_signatures(ds, out: Path, window_s=(-0.3, 0.3), n_joints: int = 3) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parts = sorted(ds.trials.part.unique())
    ncol = 3
    nrow = (len(parts) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 2.8 * nrow), squeeze=False)
    vel = ds.modality_channels("joint_velocity")
    for ax, part in zip(axes.flat, parts, strict=False):
        tid = _first_success(ds, part)
        if tid is None:
            ax.set_title(f"{part}: no snap")
            continue
        df = ds.read_trial(tid, vel)
        snap = float(ds.meta(tid).snap_times[0])
        t = df["t"].to_numpy() - snap
        sel = (t >= window_s[0]) & (t <= window_s[1])
        cols = [c for c in vel if df[c].notna().all()]
        # prominence: peak deviation from the pre-snap mean within 50 ms after the snap
        pre = (t >= -0.1) & (t < 0)
        post = (t >= 0) & (t <= 0.05)
        prom = {c: float(np.abs(df[c][post] - df[c][pre].mean()).max()) for c in cols}
        for c in sorted(cols, key=prom.get, reverse=True)[:n_joints]:
            ax.plot(t[sel], df[c][sel], lw=1.2, label=c.replace("joint_vel_", "q"))
        ax.axvline(0.0, color="k", ls="--", lw=0.8)
        ax.set_title(f"{part} (trial {tid})", fontsize=9)
        ax.set_xlabel("t - snap [s]", fontsize=8)
        ax.set_ylabel("joint velocity [rad/s]", fontsize=8)
        ax.legend(fontsize=7, loc="upper left")
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(parts) :]:
        ax.axis("off")
    fig.suptitle("Snap signatures on the most prominent joints", fontsize=11)
    fig.tight_layout()
    path = _save(fig, out / "snap_signatures.png")
    plt.close(fig)
    return path


def modalities(ds, out: Path, trial_id: int) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    present = [m for m in MODALITIES if any(c.modality == m for c in ds.channels)]
    fig, axes = plt.subplots(len(present), 1, figsize=(9, 1.7 * len(present)), sharex=True)
    df = ds.read_trial(trial_id)
    meta = ds.meta(trial_id)
    t = df["t"].to_numpy()
    for ax, mod in zip(np.atleast_1d(axes), present, strict=True):
        for c in ds.modality_channels(mod):
            if df[c].notna().any():
                ax.plot(t, df[c], lw=0.9, label=c)
        for s in meta.snap_times:
            ax.axvline(s, color="k", ls="--", lw=0.8)
        unit = next(c.unit for c in ds.channels if c.modality == mod)
        ax.set_ylabel(f"{mod}\n[{unit}]", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=5, loc="upper left", ncol=4)
    np.atleast_1d(axes)[-1].set_xlabel("t [s]")
    fig.suptitle(
        f"trial {trial_id}: {meta.robot} {meta.part} "
        f"{'? ' if meta.speed_mm_s is None else f'{meta.speed_mm_s:.0f} '}mm/s, {meta.outcome}",
        fontsize=10,
    )
    fig.tight_layout()
    path = _save(fig, out / f"modalities_trial_{trial_id}.png")
    plt.close(fig)
    return path


def make_plots(
    path: str | Path,
    out: str | Path | None = None,
    trial_id: int | None = None,
    window_s=(-0.3, 0.3),
    n_joints: int = 3,
) -> list[Path]:
    ds = open_dataset(path)
    out = Path(out) if out is not None else Path(path) / "plots"
    tid = trial_id if trial_id is not None else _first_success(ds)
    if tid is None:
        raise SnapfitError("no successful trial with a snap label to plot", path)
    return [snap_signatures(ds, out, window_s, n_joints), modalities(ds, out, int(tid))]


def main(cfg: DictConfig) -> None:
    paths = make_plots(
        dataset_arg(cfg), cfg.out, cfg.trial_id, tuple(cfg.window_s), int(cfg.n_joints)
    )
    for p in paths:
        print(f"wrote {p}")
