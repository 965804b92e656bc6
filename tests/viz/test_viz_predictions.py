"""checkpoint=DIR: streaming p(snap), threshold and detection events beside the ground truth."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from viz_rrdread import marker_peak_ns, recordings

from snapfit.app import check_overrides
from snapfit.dataset import Dataset, write_dataset
from snapfit.errors import SnapfitError
from snapfit.loaders import Protocol, SplitSpec, build_windows, split_trials
from snapfit.models import StreamingDetector, TrainConfig, get, load
from snapfit.viz.app import main
from trialgen import channels, fixture_trials


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A fixture dataset and a real checkpoint (a small CNN fitted here, saved, reloaded).

    Fitted in-process with the model zoo's own API: a `snapfit train` subprocess costs
    tens of seconds of interpreter + torch start-up on a busy machine.
    """
    torch.set_num_threads(1)
    root = tmp_path_factory.mktemp("viz_pred")
    ds_path = root / "ds"
    write_dataset(ds_path, fixture_trials(24), channels(), trials_per_file=8)
    ds = Dataset(ds_path)
    ch = ds.modality_channels("joint_velocity")
    proto = Protocol(window=24, pre_s=0.02, transient_s=0.12, pos_stride=2, neg_per_trial=20)
    ids = split_trials(ds.trials, SplitSpec(name="kfold", k=4, fold=0, val_fraction=0.25))
    sets = {k: build_windows(ds, ds.trials.loc[v], ch, proto) for k, v in ids.items()}
    det = get("cnn1d", width=8, head=8)
    det.fit(
        sets["train"], sets["val"], TrainConfig(epochs=5, lr=1e-2, patience=100, progress=False)
    )
    ckpt = root / "checkpoint"
    det.save(ckpt)
    return ds_path, ckpt


def test_streaming_probability_threshold_and_events(
    trained: tuple[Path, Path], tmp_path: Path
) -> None:
    ds_path, ckpt = trained
    ds = Dataset(ds_path)
    trial = 2
    out = tmp_path / "p.rrd"
    main(
        check_overrides(
            "viz", [f"dataset={ds_path}", f"trial={trial}", f"checkpoint={ckpt}", f"out={out}"]
        )
    )
    ents = recordings(out)[f"trial-{trial}"]

    # recompute what the robot would have seen: the same detector streamed sample by sample
    det = load(ckpt)
    t, x, _ = ds.read_arrays(trial, list(det.channels))
    sd = StreamingDetector(det)
    p, rows = sd.run(x)
    valid = np.isfinite(p)
    assert 0 < valid.sum() < len(t)  # NaN until the first full window

    got = ents["/detector/p"]
    assert got.rows == int(valid.sum())
    np.testing.assert_allclose(got.times_s(), t[valid], atol=1e-9)
    np.testing.assert_allclose(np.ravel(got.columns["Scalars:scalars"]), p[valid], rtol=1e-5)
    thr = ents["/detector/threshold"]
    np.testing.assert_allclose(np.ravel(thr.columns["Scalars:scalars"]), [sd.threshold] * 2)
    snap = ds.meta(trial).snap_times
    assert marker_peak_ns(ents["/detector/snap_onset/0"]) == round(snap[0] * 1e9)
    events = [float(t[i]) for i in rows]
    if events:
        assert ents["/detector/detections"].times_ns == [round(s * 1e9) for s in events]
        assert ents["/events/detector"].rows == len(events)
    else:
        assert "/detector/detections" not in ents
    # the signals are still all there
    assert ents["/signals/load_axial"].rows == len(t)


def test_missing_checkpoint(trained: tuple[Path, Path], tmp_path: Path) -> None:
    ds_path, _ = trained
    with pytest.raises(SnapfitError, match="no config.json"):
        main(
            check_overrides(
                "viz",
                [
                    f"dataset={ds_path}",
                    "trial=1",
                    f"checkpoint={tmp_path}",
                    f"out={tmp_path / 'x.rrd'}",
                ],
            )
        )
