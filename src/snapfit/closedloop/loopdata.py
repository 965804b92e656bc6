"""Closed-loop episodes as a snapfit/1 dataset: the loop's recordings to train its detector on.

What a cell would record to train the detector it runs: the holding arm's measured joint
velocities at 100 Hz, exactly what the loop streams to the detector (``series/joint_vel_j``
of each episode, ``closedloop/trial.py``), with the trial's label onsets (``onset_labels_s``:
the depth crossing the latch's peak, the synthesis's label) and its outcome. One trial per
episode, its samples from the episode's first tick (pick-up, transport and insertion: the
detector's stream runs through all of them; its gate opens in the insertion phase).

Input is a closed-loop job directory (``summary.json`` + ``episodes/trial-XXX``): the job's
config says which robot held the mate and what part and seed ran. ``snapfit closedloop
save_dataset=DIR`` calls :func:`job_to_dataset` after the job.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from snapfit.closedloop.episode import Episode, load_episode
from snapfit.dataset.schema import SAMPLE_RATE_HZ, Channel, Trial, TrialMeta, standard_channels
from snapfit.dataset.store import write_dataset
from snapfit.errors import SnapfitError


def loop_channels() -> list[Channel]:
    """The joint_velocity channels of the standard suite (names, units, frames, nullability
    as hold-role synthesis writes them): the modality the loop's detector is fed."""
    return [c for c in standard_channels() if c.modality == "joint_velocity"]


def _job_config(job: Path) -> dict[str, Any]:
    path = job / "summary.json"
    if not path.is_file():
        raise SnapfitError("not a closed-loop job directory (no summary.json)", job)
    try:
        doc = json.loads(path.read_text())
        cfg = doc["config"]
        _ = cfg["robots"][0], cfg["part"], cfg["seed"], cfg["controller"]["name"]
    except (json.JSONDecodeError, KeyError, IndexError, TypeError) as e:
        raise SnapfitError(f"summary.json is not a closed-loop summary ({e!r})", path) from None
    return cfg


#: which time a trial's ``snap_times`` hold: ``label`` = the law's onsets (the depth crossing
#: the latch's peak; the synthesis's label and the loop's ``latency_onset_ms`` reference);
#: ``snap_through`` = the end of the latch drop (``snap_s``, the loop's ``latency_ms``
#: reference), where the holding arm's joints start to move: in the loop they stay at the
#: noise floor for most of the ~150 ms drop (README, closed loop), so a causal positive 30-50
#: ms after a label onset holds no snap yet
ONSETS = ("label", "snap_through")


def episode_trial(ep_dir: Path, trial_id: int, cfg: dict[str, Any], onsets: str = "label") -> Trial:
    """One episode as a hold-role trial of the holding robot (``cfg["robots"][0]``)."""
    ep = load_episode(ep_dir)
    names = sorted(k for k in ep.series if k.startswith("joint_vel_"))
    if not names:
        raise SnapfitError("episode has no joint_vel_* series (the detector's input)", ep_dir)
    t = np.asarray(ep.t, np.float64)
    dt = np.diff(t)
    if t.size < 2 or not np.allclose(dt, 1.0 / SAMPLE_RATE_HZ, rtol=0, atol=1e-6):
        raise SnapfitError(f"episode time is not a {SAMPLE_RATE_HZ:.0f} Hz grid", ep_dir)
    data = {}
    for name in names:
        v = np.asarray(ep.series[name], np.float32)
        if not np.isfinite(v).all():
            raise SnapfitError(f"episode series {name} holds NaN/inf", ep_dir)
        data[name] = v
    m = ep.meta
    t0 = float(t[0])
    try:
        through = m["snap_s"]
        if onsets == "label":
            snaps = [float(x) - t0 for x in m["onset_labels_s"]]
        else:  # every latch passed (a multi-latch part's), else the first one's
            passed = [e.get("seated_s") for e in m.get("latches") or []]
            passed = [x for x in passed if x is not None] or ([] if through is None else [through])
            snaps = [float(x) - t0 for x in passed]
        stop = m["trigger_s"] if m["trigger_s"] is not None else m["guard_halt_s"]
        extra = {
            "source": "closedloop",
            "episode": ep_dir.name,
            "loop_trial": int(m["trial"]),
            "controller": m["controller"],
            "detector": m["detector"],
            # the end of the latch drop (first latch passed), on the dataset's clock: in the
            # loop it follows the label onset by the drop time (README, closed loop)
            "snap_through_s": None if through is None else float(through) - t0,
            "label_onsets_s": [float(x) - t0 for x in m["onset_labels_s"]],
            "snap_times_are": onsets,
            "verdict": m.get("verdict"),
            "F_max_N": m["F_max_N"],
            "robots": list(cfg["robots"]),  # [holding, inserting]
            # the causal protocol's hard negatives (loaders/windows.py): first contact, the
            # insertion's stop (VIC trigger or force guard) and every DS phase switch
            # (grasp, transport, the insertion's start: the holding arm's motion changes)
            "contact_time": _first_contact(ep, t0),
            "stop_time": None if stop is None else float(stop) - t0,
            "events": {"phase_switch": _phase_switches(ep, t0)},
        }
        meta = TrialMeta(
            trial_id=trial_id,
            robot=str(cfg["robots"][0]),  # the holding arm: the one whose joints are recorded
            part=str(m["part"]),
            role="hold",
            speed_mm_s=None,  # the DS sets the approach speed; no commanded push speed
            misalignment_mm=float(m["misalignment_mm"]),
            outcome=str(m["outcome"]),
            snap_times=snaps,
            annotation_source="sim",
            variant="nominal",
            seed=int(cfg["seed"]),
            extra=extra,
        )
    except (KeyError, TypeError, ValueError) as e:
        raise SnapfitError(f"episode.json lacks the closed-loop metrics ({e!r})", ep_dir) from None
    return Trial(meta, data)


def _first_contact(ep: Episode, t0: float) -> float | None:
    """The first tick with the parts in contact (depth > 0; NaN before the insertion phase):
    within one 10 ms tick after the law's own contact time."""
    depth = ep.series.get("depth_mm")
    hit = [] if depth is None else np.flatnonzero(np.nan_to_num(depth, nan=-1.0) > 0.0)
    return float(ep.t[hit[0]]) - t0 if len(hit) else None


def _phase_switches(ep: Episode, t0: float) -> list[list[float]]:
    phase = ep.series.get("phase")
    if phase is None:
        return []
    return [[float(ep.t[k]) - t0] for k in np.flatnonzero(np.diff(phase) != 0) + 1]


def job_to_dataset(job: str | Path, out: str | Path, onsets: str = "label") -> dict[str, Any]:
    """Write the job's episodes as a new snapfit/1 dataset at ``out``; returns its info.
    ``onsets``: what the trials' ``snap_times`` are (``ONSETS``)."""
    if onsets not in ONSETS:
        raise SnapfitError(f"save_dataset_onsets must be one of {ONSETS}, got {onsets!r}")
    job = Path(job)
    cfg = _job_config(job)
    eps = sorted((job / "episodes").glob("trial-[0-9][0-9][0-9]"))
    if not eps:
        raise SnapfitError("closed-loop job has no episodes/trial-XXX (save_episodes=false?)", job)
    trials = [episode_trial(p, int(p.name.split("-")[1]), cfg, onsets) for p in eps]
    channels = loop_channels()
    known = {c.name for c in channels}
    for p, tr in zip(eps, trials, strict=True):
        if set(tr.data) - known:
            raise SnapfitError(f"episode has joints beyond {sorted(known)}", p)
    provenance = {
        "generator": "snapfit closedloop save_dataset",
        "source": "closed-loop episodes (the holding arm's joint velocities fed to the detector)",
        "config": {k: cfg[k] for k in sorted(cfg) if k != "part_spec"},
        "snap_times": onsets,
    }
    return write_dataset(out, trials, channels, provenance=provenance, split_seed=int(cfg["seed"]))
