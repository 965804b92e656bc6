"""The loaders' structured configs: how windows are cut (``Protocol``, conf/protocol/*) and
how trials are split (``SplitSpec``, conf/split/*). The dataclass defaults are the values;
a group option states only what it changes."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from snapfit.errors import SnapfitError
from snapfit.structured import from_node

PROTOCOLS = ("segmented", "streaming", "causal")
#: default (lag_min_s, lag_max_s) per protocol; causal: anti-alias group delay + one sample
#: rounded up to whole samples, and the last positive window <= 50 ms after the onset
LAGS = {"streaming": (0.0, 0.25), "causal": (0.03, 0.05)}


@dataclass  # not frozen: also the hydra schema of the protocol group
class Protocol:
    """How windows are cut and labelled. Times in seconds, converted with the sample rate."""

    name: str = "segmented"
    window: int = 50  # T samples (500 ms at 100 Hz, the paper's)
    # segmented
    pre_s: float = 0.05  # samples before onset a positive must include
    transient_s: float = 0.25  # samples after onset a positive must include
    pos_stride: int = 2
    neg_stride: int = 1
    guard_s: float = 0.1  # clearance of negatives from any transient
    neg_per_trial: int | None = None
    # streaming and causal (positive iff lag_min_s <= window end - onset <= lag_max_s);
    # None: the protocol's own (LAGS; causal's derivation in conf/protocol/causal.yaml)
    lag_min_s: float | None = None
    lag_max_s: float | None = None
    stride: int = 1
    # causal: windows whose onset lag is in [0, lag_min_s) (not yet visible) or in
    # (lag_max_s, lag_max_s + gap_s] (too old to be on time) are left out, neither positive
    # nor negative. None: every window that still holds the onset (gap = the rest of the
    # window). Why: after its first alarm the event detector is refractory for
    # event.refractory_s (1 s), so what it says on these windows is acted on only when it
    # missed the on-time ones, and then a late alarm is a late detection, not a false one;
    # labelling them negative taught the model to suppress the very evidence of the snap
    # (SnapNet T=50, paper FR3 data: test AUPRC 0.08 with gap_s=0.03, 0.65 with the window's
    # rest; event recall at tau 19/54 vs 41/54; README "Latency").
    # A negative with a hard-negative event (first contact, release, a confounder) in its
    # most recent hard_s is kept even when neg_per_trial / neg_stride thin the rest.
    gap_s: float | None = None
    # causal: windows ending up to lead_s BEFORE an onset are left out too. 0 (default):
    # they are negatives. Why one may want it: the event metric credits an alarm up to
    # event.early_s (0.05 s) before a label onset, and labels carry an annotation jitter
    # (synthesis: 10 ms sd, assumed), so a negative there teaches the model to withhold
    # an alarm the metric would count; on a part whose contact and latch rise come just
    # before the snap (lens_frame, README "Window length") such negatives hold nearly the
    # evidence of the positives after it.
    lead_s: float = 0.0
    hard_s: float = 0.1

    def __post_init__(self) -> None:
        if self.name not in PROTOCOLS:
            raise SnapfitError(f"unknown protocol {self.name!r} (choose from {PROTOCOLS})")
        lo, hi = LAGS.get(self.name, LAGS["streaming"])
        self.lag_min_s = lo if self.lag_min_s is None else self.lag_min_s
        self.lag_max_s = hi if self.lag_max_s is None else self.lag_max_s
        if self.window < 4:
            raise SnapfitError(f"window must be at least 4 samples, got {self.window}")
        for k in ("pos_stride", "neg_stride", "stride"):
            if getattr(self, k) < 1:
                raise SnapfitError(f"protocol.{k} must be >= 1, got {getattr(self, k)}")
        for k in (
            "pre_s", "transient_s", "guard_s", "lag_min_s", "lag_max_s", "gap_s", "lead_s",
            "hard_s",
        ):  # fmt: skip
            if getattr(self, k) is not None and getattr(self, k) < 0:
                raise SnapfitError(f"protocol.{k} must be >= 0, got {getattr(self, k)}")
        if self.lag_max_s < self.lag_min_s:
            raise SnapfitError("protocol.lag_max_s must not be below lag_min_s")

    @classmethod
    def from_config(cls, node: Any) -> Protocol:
        return from_node(cls, node, "protocol")


KINDS = ("random", "kfold", "lopo", "cross_robot")


@dataclass  # not frozen: also the hydra schema of the split group
class SplitSpec:
    name: str = "random"
    seed: int | None = None
    k: int = 5
    fold: int = 0
    part: str | None = None
    train_robot: str = "fr3"
    test_robot: str = "heal"
    val_fraction: float = 0.1

    def __post_init__(self) -> None:
        if self.name not in KINDS:
            raise SnapfitError(f"unknown split {self.name!r} (choose from {KINDS})")
        if self.k < 2:
            raise SnapfitError(f"split.k must be >= 2, got {self.k}")
        if self.name == "kfold" and not 0 <= self.fold < self.k:
            raise SnapfitError(f"kfold: fold must be in 0..{self.k - 1}, got {self.fold}")
        if not 0.0 < self.val_fraction < 1.0:
            raise SnapfitError(f"split.val_fraction must be in (0, 1), got {self.val_fraction}")

    @classmethod
    def from_config(cls, node: Any) -> SplitSpec:
        return from_node(cls, node, "split")


def store() -> None:
    """Register the group schemas in hydra's ConfigStore (``snapfit.schemas`` calls it)."""
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    cs.store(group="protocol", name="protocol_schema", node=Protocol)
    cs.store(group="split", name="split_schema", node=SplitSpec)
