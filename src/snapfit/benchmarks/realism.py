"""How much the trial structure gives the label away: contact and stop overlap of windows.

    python -m snapfit.benchmarks.realism DATASET [--protocol segmented]

For the chosen protocol's windows over every trial it prints the share of negatives that
overlap contact (first touch, ``extra.contact_time``, to the gripper's release or the
trial's end), and of positives and negatives that hold first contact or the trajectory
stop. A benchmark where only positives overlap contact is a contact detector's benchmark.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from snapfit.dataset.reader import Dataset
from snapfit.loaders.windows import Protocol, window_index


def _extra(e) -> dict:
    return json.loads(e) if isinstance(e, str) else dict(e or {})


def overlap_stats(ds: Dataset, proto: Protocol) -> dict[str, float]:
    trials = ds.trials
    rate = ds.sample_rate_hz
    idx = window_index(trials, proto, rate)
    rows = {}
    for tid, n, extra in zip(trials["trial_id"], trials["n_samples"], trials["extra"], strict=True):
        e = _extra(extra)
        c = e.get("contact_time")
        rel = e.get("release_time")
        end = (rel + e.get("timeline", {}).get("release_s", 0.0)) if rel is not None else n / rate
        stop = e.get("stop_time")
        rows[int(tid)] = (
            None if c is None else (round(c * rate), round(end * rate)),
            None if stop is None else round(stop * rate),
        )
    T = proto.window
    a = idx["start"].to_numpy()
    lab = idx["label"].to_numpy()
    contact = np.zeros(len(a), bool)
    first = np.zeros(len(a), bool)
    stop = np.zeros(len(a), bool)
    for k, tid in enumerate(idx["trial_id"].to_numpy()):
        span, st = rows[int(tid)]
        if span is not None:
            contact[k] = a[k] < span[1] and a[k] + T > span[0]
            first[k] = a[k] <= span[0] < a[k] + T
        if st is not None:
            stop[k] = a[k] <= st < a[k] + T
    pos, neg = lab == 1, lab == 0
    share = lambda m, sel: float(m[sel].mean()) if sel.any() else float("nan")  # noqa: E731
    return {
        "windows": float(len(a)),
        "positives": float(pos.sum()),
        "neg_overlap_contact": share(contact, neg),
        "pos_overlap_contact": share(contact, pos),
        "neg_hold_first_contact": share(first, neg),
        "pos_hold_first_contact": share(first, pos),
        "neg_hold_stop": share(stop, neg),
        "pos_hold_stop": share(stop, pos),
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m snapfit.benchmarks.realism")
    ap.add_argument("dataset")
    ap.add_argument("--protocol", default="segmented", choices=["segmented", "streaming", "causal"])
    args = ap.parse_args(argv)
    stats = overlap_stats(Dataset(args.dataset), Protocol(name=args.protocol))
    for k, v in stats.items():
        print(f"{k:24s} {v:10.3f}" if k not in ("windows", "positives") else f"{k:24s} {v:10.0f}")


if __name__ == "__main__":
    main()
