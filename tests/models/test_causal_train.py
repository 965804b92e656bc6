"""protocol=causal with the zoo: the models only see windows + labels (issue 19)."""

from __future__ import annotations

from pathlib import Path

import pytest

from snapfit.dataset import open_dataset, write_dataset
from snapfit.models.train import run
from trialgen import channels, fixture_trials


@pytest.fixture(scope="module")
def contact_ds(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The fixture trials with a first contact 0.3 s before the snap (as synthetic data)."""
    trials = fixture_trials(24)
    for t in trials:
        s = t.meta.snap_times[0] if t.meta.snap_times else 0.8
        t.meta.extra = {"contact_time": max(s - 0.3, 0.05), "release_time": s + 0.4}
    path = tmp_path_factory.mktemp("causal") / "ds"
    write_dataset(path, trials, channels(), trials_per_file=8)
    return path


@pytest.mark.parametrize(
    "model", [{"name": "cnn1d", "width": 8, "head": 8}, {"name": "threshold"}], ids=str
)
def test_tiny_causal_train(contact_ds: Path, tmp_path: Path, model: dict) -> None:
    cfg = {
        "dataset": str(contact_ds),
        "model": model,
        "modality": {"name": "joint_velocity"},
        "protocol": {"name": "causal", "window": 24, "lag_min_s": 0.03, "lag_max_s": 0.05},
        "split": {"name": "kfold", "k": 4, "fold": 0, "seed": 0},
        "train": {"epochs": 2, "progress": False},
        "event": {"tolerance_s": 0.3},
    }
    r = run(cfg, tmp_path / "r")
    assert open_dataset(contact_ds).trials["extra"].notna().all()
    for k in ("train", "val", "test"):
        c = r["counts"][k]
        assert 0 < c["positives"] <= 3 * c["trials"] < c["windows"]
    assert r["event"]["onsets"] > 0 and r["window"]["positives"] > 0
    assert (tmp_path / "r/checkpoint/config.json").is_file()


def test_choose_follows_the_stated_rule() -> None:
    from snapfit.models.operating import choose

    rows = [
        {
            "threshold": 0.3,
            "recall": 1.0,
            "fa_per_min": 3.0,
            "latency_p50_ms": 20,
            "latency_p95_ms": 30,
        },
        {
            "threshold": 0.5,
            "recall": 1.0,
            "fa_per_min": 0.5,
            "latency_p50_ms": 30,
            "latency_p95_ms": 60,
        },
        {
            "threshold": 0.7,
            "recall": 0.96,
            "fa_per_min": 0.0,
            "latency_p50_ms": 40,
            "latency_p95_ms": 50,
        },
        {
            "threshold": 0.9,
            "recall": 0.80,
            "fa_per_min": 0.0,
            "latency_p50_ms": 50,
            "latency_p95_ms": 40,
        },
    ]
    c = choose(rows, min_recall=0.95, max_fa_per_min=1.0)
    assert c["threshold"] == 0.7 and c["rule_met"]  # lowest p95 among the admissible
    c = choose(rows, min_recall=0.99, max_fa_per_min=0.1)  # none admissible
    assert c["threshold"] == 0.7 and not c["rule_met"]  # in the FA budget, highest recall
    short = [{**r, "recall": min(r["recall"], 0.98)} for r in rows]
    c = choose(short, min_recall=0.99, max_fa_per_min=1.0)
    assert c["threshold"] == 0.5 and not c["rule_met"]  # the budget spent on recall
    over = [{**r, "fa_per_min": r["fa_per_min"] + 2.0} for r in rows]  # none in the budget
    assert choose(over, 0.95, 1.0)["threshold"] == 0.7  # fewest FA, then highest recall
    none = [{**r, "recall": None, "latency_p50_ms": None, "latency_p95_ms": None} for r in rows]
    assert choose(none, 0.95, 1.0)["threshold"] is None  # no onset: nothing chosen
    few = [{**r, "onsets": 5} for r in rows]  # too few onsets to trust a recall of 0.95
    c = choose(few, 0.95, 1.0, min_onsets=20)
    assert c["threshold"] is None and "min_onsets" in c["note"]
    assert choose(few, 0.95, 1.0, min_onsets=5)["threshold"] == 0.7


def test_train_stores_the_operating_point_and_eval_writes_the_curve(
    contact_ds: Path, tmp_path: Path
) -> None:
    import json

    from omegaconf import OmegaConf

    import snapfit.models as M
    from snapfit.models.evaluate import main as evaluate_main
    from snapfit.models.operating import GRID

    proto = {"name": "causal", "window": 24, "lag_min_s": 0.03, "lag_max_s": 0.05}
    cfg = {
        "dataset": str(contact_ds),
        "model": {"name": "threshold"},
        "modality": {"name": "joint_velocity"},
        "protocol": proto,
        "split": {"name": "kfold", "k": 4, "fold": 0, "seed": 0},
        "train": {"progress": False},
        "event": {"tolerance_s": 0.3, "min_onsets": 1},  # a small fixture
    }
    r = run(cfg, tmp_path / "r")
    op = r["operating_point"]
    assert len(op["curve"]) == len(GRID) and op["chosen"]["threshold"] in GRID
    assert op["chosen"]["subset"] == "val" and "rule" in op["chosen"]
    det = M.load(tmp_path / "r/checkpoint")
    assert det.meta["operating_point"]["threshold"] == op["chosen"]["threshold"]
    assert r["event_operating_point"]["threshold"] == op["chosen"]["threshold"]
    ev = OmegaConf.create(
        {
            "checkpoint": str(tmp_path / "r/checkpoint"),
            "dataset": str(contact_ds),
            "split": {"name": "kfold", "k": 4, "fold": 0, "seed": 0},
            "protocol": None,
            "subset": "val",
            "seed": 0,
            "curve": str(tmp_path / "curve"),
            "event": {"tolerance_s": 0.3, "min_onsets": 1},
        }
    )
    s = evaluate_main(ev)
    lines = (tmp_path / "curve.csv").read_text().splitlines()
    assert lines[0] == "threshold,onsets,recall,fa_per_min,latency_p50_ms,latency_p95_ms"
    assert len(lines) == 1 + len(GRID)
    assert (tmp_path / "curve.png").read_bytes()[:4] == b"\x89PNG"
    # on the same validation trials eval's rule picks what training stored
    assert s["operating_curve"]["chosen"]["threshold"] == op["chosen"]["threshold"]
    json.dumps(s)


def test_max_windows_keeps_the_hard_negatives(contact_ds: Path) -> None:
    import numpy as np

    from snapfit.loaders import Protocol, build_windows
    from snapfit.loaders.windows import window_index

    ds = open_dataset(contact_ds)
    proto = Protocol(name="causal", window=24)
    idx = window_index(ds.trials.sort_values("trial_id"), proto, ds.sample_rate_hz)
    n_hard, n_pos = int(idx["hard"].sum()), int(idx["label"].sum())
    assert n_hard >= 2 * 10 * 19  # contact + release, 10 windows each, most trials
    cap = n_pos + n_hard + 30
    ws = build_windows(ds, ds.trials, ds.modality_channels("joint_velocity"), proto, 0, cap)
    assert len(ws) == cap and ws.positives == n_pos
    # every hard negative survived: its (trial, start) is still in the set
    offs = {t: r0 for t, (r0, _) in ws.trial_rows.items()}
    kept = {(int(t), int(s) - offs[int(t)]) for t, s in zip(ws.trial_ids, ws.starts, strict=True)}
    hard = idx[idx["hard"]]
    assert {(int(t), int(s)) for t, s in zip(hard["trial_id"], hard["start"], strict=True)} <= kept
    assert np.isin(ws.labels, [0, 1]).all()


def test_resample_draws_each_epochs_negatives_afresh(contact_ds: Path) -> None:
    import numpy as np

    from snapfit.loaders import Protocol, build_windows
    from snapfit.models import get
    from snapfit.models.config import TrainConfig

    ds = open_dataset(contact_ds)
    proto = Protocol(name="causal", window=24)
    pool = build_windows(ds, ds.trials, ds.modality_channels("joint_velocity"), proto, 0)
    n_pos, n_hard = pool.positives, int(pool.hard.sum())
    cap = n_pos + n_hard + 30
    a, b = pool.thinned(cap, 1), pool.thinned(cap, 2)
    for d in (a, b):  # each draw: every positive and hard negative, 30 easy negatives
        assert len(d) == cap and pool.labels[d].sum() == n_pos and pool.hard[d].sum() == n_hard
    assert set(a) != set(b)  # ... but not the same 30
    # a model without epochs is thinned once; a torch model keeps the pool and draws
    # `cap` windows every epoch (its epochs cost the same as a capped run's)
    cfg = TrainConfig(epochs=2, max_windows=cap, resample=True, progress=False)
    torch_det = get("cnn1d", width=8, head=8)
    torch_det.fit(pool, pool, cfg)
    assert get("threshold").resamples is False and torch_det.resamples is True
    assert len(np.unique(np.concatenate([a, b]))) > cap
