"""Snap labels: sidecar label files, ``snapfit label propose`` and ``snapfit label apply``.

A label file is CSV (``trial,onset_s,source[,outcome]``, one row per onset)
or JSON (a list of such objects, or ``{"labels": [...]}``). A row with an
empty ``onset_s`` says explicitly that the trial has no snap. For ingest, rows
may be keyed by recording instead (``file,onset_s,source[,outcome]``: one labels
file for a folder of recordings); ingest's ``label_time`` states the time base.

``apply`` never replaces labels silently: a trial whose stored onsets differ
from the file's is refused unless ``force=true``, and the replaced onsets and
their source are kept in the trial's ``extra.label_history``. The change is a
metadata-only commit: a new ``meta`` generation through the store's own
commit protocol (``DatasetWriter.replace_trial_metadata`` + ``commit``);
data files are not touched.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
from omegaconf import DictConfig
from scipy.signal import find_peaks

from snapfit.dataset.atomic import replace_into, temp_sibling
from snapfit.dataset.reader import Dataset
from snapfit.dataset.schema import ANNOTATION_SOURCES, OUTCOMES, SAMPLE_RATE_HZ, TRIAL_SCHEMA
from snapfit.dataset.store import DatasetWriter
from snapfit.errors import SnapfitError

SAME_ONSET_S = 0.005  # onsets closer than this are the same label (half a 100 Hz sample)


@dataclass
class LabelSet:
    """Onsets per trial from one label file."""

    path: Path
    by_trial: dict[Any, list[float]] = field(default_factory=dict)  # trial id or file name
    sources: dict[Any, str] = field(default_factory=dict)
    outcomes: dict[Any, str] = field(default_factory=dict)
    key: str = "trial"  # trial | file

    @property
    def trials(self) -> list[int]:
        return sorted(self.by_trial)

    def has(self, trial_id: int) -> bool:
        return trial_id in self.by_trial

    def onsets(self, trial_id: int) -> list[float]:
        return sorted(self.by_trial[trial_id])

    def source(self, trial_id: int) -> str:
        return self.sources[trial_id]


def _rows(path: Path) -> list[dict[str, Any]]:
    if not path.is_file():
        raise SnapfitError("label file not found", path)
    try:
        if path.suffix.lower() == ".json":
            raw = json.loads(path.read_text())
            rows = raw["labels"] if isinstance(raw, dict) else raw
            if not isinstance(rows, list):
                raise ValueError("expected a list of {trial, onset_s, source} objects")
            return [dict(r) for r in rows]
        df = pd.read_csv(path, dtype={"source": str, "outcome": str}, keep_default_na=True)
        return df.to_dict("records")
    except (ValueError, KeyError, TypeError, OSError, pd.errors.ParserError) as e:
        raise SnapfitError(f"unreadable label file ({e.__class__.__name__}: {e})", path) from None


def _missing(v: Any) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v)) or v == ""


def read_label_file(path: Path, default_source: str = "manual") -> LabelSet:
    path = Path(path)
    rows = _rows(path)
    key = "file" if rows and "file" in rows[0] and "trial" not in rows[0] else "trial"
    out = LabelSet(path, key=key)
    for i, r in enumerate(rows, start=1):
        where = f"row {i}"
        if key not in r or _missing(r[key]):
            raise SnapfitError(
                f"{where}: no {key} (columns: trial or file, onset_s, source[, outcome])", path
            )
        try:
            tid = int(r["trial"]) if key == "trial" else str(r["file"]).strip()
            onset = None if _missing(r.get("onset_s")) else float(r["onset_s"])
        except (TypeError, ValueError):
            raise SnapfitError(f"{where}: {key}/onset_s are not numbers", path) from None
        source = default_source if _missing(r.get("source")) else str(r["source"]).strip()
        if source not in ANNOTATION_SOURCES:
            raise SnapfitError(f"{where}: unknown source {source!r} ({ANNOTATION_SOURCES})", path)
        if onset is not None and (not math.isfinite(onset) or onset < 0):
            raise SnapfitError(f"{where}: onset_s must be a time >= 0 s, got {onset}", path)
        if tid in out.sources and out.sources[tid] != source:
            raise SnapfitError(
                f"{where}: {key} {tid} has rows with sources {out.sources[tid]!r} and {source!r}",
                path,
            )
        out.sources[tid] = source
        onsets = out.by_trial.setdefault(tid, [])
        if onset is not None:
            onsets.append(onset)
        if not _missing(r.get("outcome")):
            if tid in out.outcomes and out.outcomes[tid] != r["outcome"]:
                raise SnapfitError(f"{where}: {key} {tid} has rows with two outcomes", path)
            if r["outcome"] not in OUTCOMES:
                raise SnapfitError(f"{where}: unknown outcome {r['outcome']!r}", path)
            out.outcomes[tid] = str(r["outcome"])
    if not out.by_trial:
        raise SnapfitError("label file holds no labels", path)
    return out


# -- propose ---------------------------------------------------------------------------


def _robust_z(v: np.ndarray, axis: int = 0) -> np.ndarray:
    med = np.median(v, axis=axis, keepdims=True)
    mad = 1.4826 * np.median(np.abs(v - med), axis=axis, keepdims=True)
    return (v - med) / np.where(mad > 0, mad, 1e-12)


def transient_score(x: np.ndarray) -> np.ndarray:
    """How unusual each sample-to-sample change is, pooled over channels.

    score[i] describes the step from sample i to i+1: each channel's change is
    put in robust z units (median / MAD, so quiet-time variability sets the
    scale whatever the unit), squared and summed over channels (a snap moves
    all joints at once), and that energy is itself robust-z scored, so the
    threshold means the same for 1 or 7 channels.
    """
    x = x[:, np.isfinite(x).any(axis=0)]
    if x.size == 0 or len(x) < 3:
        return np.zeros(max(len(x) - 1, 0))
    x = np.where(np.isfinite(x), x, np.nanmedian(x, axis=0))
    energy = (_robust_z(np.diff(x, axis=0)) ** 2).sum(axis=1)
    return _robust_z(energy)


def propose_onsets(
    t: np.ndarray, x: np.ndarray, threshold: float, min_separation_s: float, max_per_trial: int
) -> list[tuple[float, float]]:
    """[(onset time s, peak score)] of the strongest transients, earliest first."""
    score = transient_score(x)
    if len(score) == 0:
        return []
    distance = max(1, int(round(min_separation_s * SAMPLE_RATE_HZ)))
    peaks, props = find_peaks(score, height=threshold, distance=distance)
    best = np.argsort(-props["peak_heights"], kind="stable")[:max_per_trial]
    out = []
    for k in best:
        p = int(peaks[k])
        # walk back to where the transient began: the last step still above half the
        # threshold and a tenth of the peak (a huge snap must not drag the onset back
        # into the approach's small ripples)
        floor = max(threshold / 2, 0.1 * float(score[p]))
        onset = p
        while onset > 0 and score[onset - 1] > floor:
            onset -= 1
        out.append((float(t[onset]), float(score[p])))
    return out  # strongest first


def propose(
    ds: Dataset,
    modality: str,
    threshold: float,
    min_separation_s: float,
    max_per_trial: int,
    alternatives: int = 2,
) -> pd.DataFrame:
    """One row per proposed onset (the strongest transients); weaker candidates are
    listed in ``alternatives`` ("time:score ...") for the person who checks the row."""
    rows = []
    for tid in ds.trials.index:
        t, x, _ = ds.read_arrays(int(tid), modality)
        current = ds.trials.loc[tid]
        found = propose_onsets(t, x, threshold, min_separation_s, max_per_trial + alternatives)
        picked, rest = sorted(found[:max_per_trial]), found[max_per_trial:]
        for onset, score in picked:
            rows.append(
                {
                    "trial": int(tid),
                    "onset_s": round(onset, 3),
                    "source": "proposed",
                    "score": round(score, 2),
                    "alternatives": " ".join(f"{a:.3f}:{b:.0f}" for a, b in rest),
                    "current_onsets": " ".join(f"{v:.3f}" for v in current["snap_times"]),
                    "current_source": current["annotation_source"],
                }
            )
    cols = ["trial", "onset_s", "source", "score", "alternatives", "current_onsets"]
    return pd.DataFrame(rows, columns=[*cols, "current_source"])


def propose_main(cfg: DictConfig) -> None:
    ds = Dataset(cfg.dataset)
    try:
        ds.modality_channels(cfg.modality)
    except ValueError as e:
        raise SnapfitError(str(e), ds.path) from None
    df = propose(
        ds,
        cfg.modality,
        float(cfg.threshold),
        float(cfg.min_separation_s),
        int(cfg.max_per_trial),
        int(cfg.alternatives),
    )
    out = Path(cfg.out) if cfg.out else ds.path.parent / f"{ds.path.name}-labels-proposed.csv"
    tmp = temp_sibling(out)
    df.to_csv(tmp, index=False)
    replace_into(tmp, out)
    print(
        f"proposed {len(df)} onset(s) in {df['trial'].nunique() if len(df) else 0} of {len(ds)} "
        f"trial(s) from {cfg.modality} -> {out}\n"
        "edit it (fix onset_s, set source=manual, delete false rows; a row with an empty "
        f"onset_s means no snap), then: snapfit label apply dataset={ds.path} labels={out}"
    )


# -- apply -------------------------------------------------------------------------------


def _same(a: list[float], b: list[float]) -> bool:
    return len(a) == len(b) and all(
        abs(x - y) <= SAME_ONSET_S for x, y in zip(sorted(a), sorted(b), strict=True)
    )


def apply_labels(path: str | Path, labels: LabelSet, force: bool = False) -> dict[str, Any]:
    """Merge ``labels`` into the dataset at ``path``; returns a summary of what changed."""
    if not (Path(path) / "meta" / "info.json").is_file():
        raise SnapfitError("not a snapfit dataset (no meta/info.json)", path)
    if labels.key != "trial":
        raise SnapfitError(
            "label apply needs rows keyed by trial id (a file-keyed labels file is for ingest)",
            labels.path,
        )
    writer = DatasetWriter(path)  # validates the dataset and loads its metadata
    rows = writer.existing_trials.to_pylist()
    ids = {r["trial_id"] for r in rows}
    unknown = sorted(set(labels.trials) - ids)
    if unknown:
        raise SnapfitError(
            f"labels for trial(s) {unknown} that the dataset does not hold", labels.path
        )
    generation = int(json.loads((Path(path) / "meta" / "info.json").read_text())["generation"]) + 1
    changed, confirmed, conflicts = [], [], []
    for r in rows:
        tid = r["trial_id"]
        if not labels.has(tid):
            continue
        new, before = labels.onsets(tid), list(r["snap_times"] or [])
        source = labels.source(tid)
        t_end = (r["n_samples"] - 1) / SAMPLE_RATE_HZ
        bad = [x for x in new if x > t_end + 1e-9]
        if bad:
            raise SnapfitError(
                f"trial {tid}: onset(s) {bad} s after the trial's end ({t_end:.2f} s)", labels.path
            )
        outcome = labels.outcomes.get(tid, r["outcome"])
        if _same(new, before) and source == r["annotation_source"] and outcome == r["outcome"]:
            continue
        if before and not _same(new, before) and not force:
            conflicts.append(tid)
            continue
        extra = json.loads(r["extra"] or "{}")
        extra.setdefault("label_history", []).append(
            {
                "snap_times": before,
                "annotation_source": r["annotation_source"],
                "outcome": r["outcome"],
                "replaced_in_generation": generation,
                "label_file": labels.path.name,
                "forced": bool(before and not _same(new, before)),
            }
        )
        (confirmed if _same(new, before) else changed).append(tid)
        r.update(
            snap_times=[round(x, 6) for x in new],
            annotation_source=source,
            outcome=outcome,
            extra=json.dumps(extra, sort_keys=True),
        )
    if conflicts:
        raise SnapfitError(
            f"label(s) for trial(s) {conflicts} differ from the dataset's existing labels; "
            "nothing was changed (pass force=true to replace them; the old ones are kept in "
            "extra.label_history)",
            labels.path,
        )
    summary = {"changed": changed, "confirmed": confirmed, "generation": None}
    if not changed and not confirmed:
        writer.discard()
        return summary
    writer.replace_trial_metadata(pa.Table.from_pylist(rows, schema=TRIAL_SCHEMA))
    writer.provenance = {
        "command": "label apply",
        "labels": str(labels.path),
        "force": bool(force),
        "changed": changed,
        "confirmed": confirmed,
    }
    info = writer.commit()
    summary["generation"] = info["generation"]
    return summary


def apply_main(cfg: DictConfig) -> None:
    labels = read_label_file(Path(cfg.labels), default_source=cfg.default_source)
    s = apply_labels(cfg.dataset, labels, force=bool(cfg.force))
    if s["generation"] is None:
        print(f"{cfg.dataset}: labels already match {cfg.labels}; nothing written")
        return
    print(
        f"{cfg.dataset}: metadata generation {s['generation']} — relabelled trial(s) "
        f"{s['changed']}, confirmed {s['confirmed']} (previous labels kept in extra.label_history)"
    )
