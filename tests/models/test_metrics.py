from __future__ import annotations

import numpy as np
import pytest
import torch

import snapfit.models as M
from snapfit.loaders.normalize import Normalizer
from snapfit.models.calibration import sweep_threshold
from snapfit.models.focal import focal_loss
from snapfit.models.metrics import TrialEvents, detect_events, event_metrics, window_metrics


def test_sweep_threshold_maximises_f1_by_brute_force() -> None:
    rng = np.random.default_rng(0)
    y = rng.random(300) < 0.2
    p = np.clip(y * 0.3 + rng.random(300) * 0.7, 0, 1)
    tau, f1 = sweep_threshold(y, p)
    brute = max(window_metrics(y, p, t)["f1"] for t in np.unique(p))
    assert abs(f1 - brute) < 1e-12
    assert abs(window_metrics(y, p, tau)["f1"] - brute) < 1e-12


def test_window_metrics_counts() -> None:
    y = np.array([1, 1, 0, 0, 0, 1])
    p = np.array([0.9, 0.2, 0.8, 0.1, 0.3, 0.7])
    m = window_metrics(y, p, 0.5)
    assert (m["tp"], m["fn"], m["fp"], m["tn"]) == (2, 1, 1, 2)
    assert m["precision"] == 2 / 3 and m["recall"] == 2 / 3
    assert abs(m["accuracy"] - 4 / 6) < 1e-12
    assert abs(m["auroc"] - 6 / 9) < 1e-12  # 6 of 9 positive-negative pairs ranked right


def test_focal_loss_matches_the_paper_formula() -> None:
    logits = torch.tensor([2.0, -1.0, 0.3, -3.0])
    y = torch.tensor([1.0, 0.0, 0.0, 1.0])
    p = torch.sigmoid(logits)
    a, g = 0.25, 2.0
    ref = -a * y * (1 - p) ** g * torch.log(p) - (1 - a) * (1 - y) * p**g * torch.log(1 - p)
    torch.testing.assert_close(focal_loss(logits, y, a, g), ref.mean())


def test_event_metrics_detection_latency_false_alarms() -> None:
    trials = [
        TrialEvents(1, "usb_c", [2.0], 10.0, [2.12]),  # detected, 120 ms
        TrialEvents(2, "usb_c", [3.0], 10.0, [1.0, 4.0]),  # missed (too late), 2 false alarms
        TrialEvents(3, "lens_frame", [5.0], 10.0, [5.3]),  # detected, 300 ms
        TrialEvents(4, "lens_frame", [], 30.0, [7.0]),  # no snap: 1 false alarm
    ]
    m = event_metrics(trials, tolerance_s=0.5)
    assert m["per_part"]["usb_c"]["rate"] == "1/2"
    assert m["per_part"]["lens_frame"]["rate"] == "1/1"
    assert m["trials_detected"] == "2/3"
    assert m["false_alarms"] == 3
    assert abs(m["false_alarms_per_min"] - 3 / 1.0) < 1e-12  # 60 s recorded
    assert np.allclose(m["per_trial"][0]["latency_ms"], [120.0])
    assert abs(m["latency_ms_mean"] - 210.0) < 1e-9
    assert m["no_snap_trials_clean"] == "0/1"


def test_detect_events_refractory_and_gate() -> None:
    p = np.array([np.nan, 0.9, 0.9, 0.1, 0.9, 0.9, 0.9, 0.9])
    assert detect_events(p, 0.5, 100.0, refractory_s=0.03).tolist() == [1, 4, 7]
    gate = np.array([0, 0, 0, 0, 0, 1, 1, 1], bool)
    assert detect_events(p, 0.5, 100.0, 0.03, gate).tolist() == [5]


def test_streaming_detector_events_follow_the_same_rule() -> None:
    # a detector whose probability is a known function of the window: SVM-free, torch-free
    class Last(M.Detector):
        name = "last"

        def _proba_normed(self, z: np.ndarray) -> np.ndarray:
            return z[:, -1, 0].astype(np.float64)

        # never trained or saved here
        _fit_normed = _save_state = _load_state = None

    det = Last()
    det.channels, det.window, det.threshold = ["a"], 3, 0.5
    det.normalizer = Normalizer(["a"], np.zeros(1, np.float32), np.ones(1, np.float32))
    x = np.array([0.9, 0.9, 0.9, 0.1, 0.9, 0.9, 0.9, 0.9, 0.2, 0.8], np.float32)[:, None]
    sd = M.StreamingDetector(det, refractory_s=0.03)
    p, ev = sd.run(x)
    assert np.isnan(p[:2]).all() and np.allclose(p[2:], x[2:, 0])
    assert ev.tolist() == detect_events(p, 0.5, 100.0, 0.03).tolist() == [2, 5, 9]
    gated = M.StreamingDetector(det, refractory_s=0.03, gate=lambda t, s: t >= 0.06)
    assert gated.run(x)[1].tolist() == [6, 9]
    assert all(lat >= 0 for lat in sd.latencies)


def test_one_detection_is_never_credited_to_two_onsets() -> None:
    # a two-latch part: onsets 55 ms apart, both inside the tolerance of the one detection
    one = [TrialEvents(1, "lens_frame", [1.000, 1.055], 5.0, [1.070])]
    m = event_metrics(one, tolerance_s=0.3)
    assert m["detected"] == 1 and m["recall"] == 0.5  # not 2 of 2
    assert m["per_trial"][0]["latency_ms"] == pytest.approx([15.0])  # nearest: the 2nd latch
    assert m["trials_detected"] == "0/1"
    assert m["per_part"]["lens_frame"]["latch_rate"] == "1/2"
    assert m["false_alarms"] == 0 and m["latency_from"] == "label onset"
    # what a VIC trigger acts on: the first event after the first onset, 70 ms late
    assert m["first_snap"]["recall"] == 1.0
    assert m["first_snap"]["latency_ms_p50"] == pytest.approx(70.0)
    # two detections: each latch its own, latency from each label onset
    two = [TrialEvents(1, "lens_frame", [1.000, 1.055], 5.0, [1.020, 1.070])]
    m = event_metrics(two, tolerance_s=0.3)
    assert m["recall"] == 1.0 and m["per_part"]["lens_frame"]["latch_rate"] == "2/2"
    assert m["per_trial"][0]["latency_ms"] == pytest.approx([20.0, 15.0])
    # a repeat inside an onset's window is a duplicate, not a false alarm; one outside is
    rep = [TrialEvents(1, "usb_c", [1.0], 5.0, [1.02, 1.2, 3.0])]
    m = event_metrics(rep, tolerance_s=0.3)
    assert (m["detected"], m["duplicates"], m["false_alarms"]) == (1, 1, 1)
