"""Re-score saved bench checkpoints with two event rules (issue 19 note, s30).

    python docs/measurements/event_rules/rescore.py JOB_DIR [JOB_DIR ...]

JOB_DIR is one job of a `snapfit bench -m ...` sweep (holding `result.json` and
`run/checkpoint`). For each, the test trials of the job's own config are streamed
through the checkpoint and scored per latch (`metrics.event_metrics`) at the
checkpoint's validation operating point, with the refractory rule the bench uses
(`metrics.detect_events`, 1 s) and with the latch counter's hysteresis rule
(`latchcount.latch_events`: a new event once p has fallen below half the threshold).
The first line of each job reproduces the bench's own `event_operating_point`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import snapfit.models as M
from snapfit.loaders.windows import onset_rows
from snapfit.models.latchcount import latch_events
from snapfit.models.metrics import TrialEvents, detect_events, event_metrics
from snapfit.models.streaming import stream_probabilities
from snapfit.models.train import prepare


def rescore(job: str) -> None:
    cfg = json.loads(Path(job, "result.json").read_text())["metrics"]["config"]
    prep = prepare(cfg)
    test, rate = prep["sets"]["test"], prep["dataset"].sample_rate_hz
    det = M.load(f"{job}/run/checkpoint")
    thr = det.meta["operating_point"]["threshold"]
    meta = test.trials.set_index("trial_id", drop=False)
    rules = {
        "refractory": lambda p: detect_events(p, thr, rate, 1.0),
        "hysteresis": lambda p: latch_events(p, thr),
    }
    trials: dict[str, list[TrialEvents]] = {k: [] for k in rules}
    for tid in sorted(test.trial_rows):
        x = test.trial(tid)
        p = stream_probabilities(det, x)
        row = meta.loc[tid]
        onsets = [float(s) for s in onset_rows(row["snap_times"], rate) / rate]
        for name, rule in rules.items():
            events = [float(i) / rate for i in rule(p)]
            trials[name].append(
                TrialEvents(int(tid), str(row["part"]), onsets, len(x) / rate, events)
            )
    for name, tr in trials.items():
        m = event_metrics(tr, 0.5, 0.05)
        ann = m["per_part"].get("annular_custom", {}).get("latch_rate", "-")
        print(
            f"{job} tau {thr:.3f} {name:10s} recall {m['recall']:.3f} ({m['detected']}/"
            f"{m['onsets']}) FA/min {m['false_alarms_per_min']:.2f} p50/p95 "
            f"{m['latency_ms_p50']:.0f}/{m['latency_ms_p95']:.0f} ms annular_custom {ann}"
        )


if __name__ == "__main__":
    for job in sys.argv[1:]:
        rescore(job)
