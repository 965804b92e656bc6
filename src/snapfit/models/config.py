"""The model zoo's structured configs: training (``train.*``), event scoring (``event.*``),
evaluation (``snapfit eval``) and each model's hyper-parameters (conf/model/*).

The dataclass defaults are the values: ``conf/train.yaml``, ``conf/eval.yaml`` and the
model options do not repeat them, and a model class takes its ``defaults`` from here.
Types are checked when hydra composes; ranges in ``__post_init__`` (``snapfit.structured``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING

from snapfit.errors import SnapfitError
from snapfit.structured import from_node


def _at_least(owner: str, low: float, **values: float | None) -> None:
    for k, v in values.items():
        if v is not None and v < low:
            raise SnapfitError(f"{owner}.{k} must be >= {low:g}, got {v}")


@dataclass
class TrainConfig:
    epochs: int = 60  # paper: 500, converged by ~30; early stopping ends runs sooner
    batch_size: int = 64  # paper
    lr: float = 1e-3  # paper (Adam)
    patience: int = 10  # epochs without a better validation score (train.select) before stopping
    seed: int = 0
    threads: int = 1
    focal_alpha: float = 0.25  # paper
    focal_gamma: float = 2.0  # paper
    max_windows: int | None = None  # cap on training windows (keeps positives, thins negatives)
    # draw the capped negatives afresh every epoch from the whole training pool (every
    # positive and hard negative kept) instead of once: an epoch costs the same, but over
    # the run the model sees all of the pool. Epoch-trained models only; the others are
    # thinned once. Causal SnapNet on the paper FR3 data: a pool of 126 000 windows, of
    # which a fixed 8 000-window draw sees 6 % (README "Latency").
    resample: bool = False
    progress: bool = True
    # windows per forward pass when scoring: at 128 a batch's activations stay in the
    # core's L2; measured on one thread, SnapNet scores 2.9x, 1D-CNN 1.6x, R-RNN 1.7x
    # faster than at 1024 (snapfit.benchmarks.speed models prints the current figure)
    eval_batch: int = 128
    # test F1 after every epoch (the learning-curve table): a test pass per epoch, which
    # on the paper preset cost as much as the epoch's training; off, test is scored once
    curve: bool = False
    # validate every k-th epoch (and the last): the kept state and early stopping see only
    # those epochs (patience still counts epochs). A validation pass scores every window
    # of the validation trials, ~2x an epoch's training windows: on the paper preset it was
    # ~40 % of a 1D-CNN job's CPU (cProfile, Table III cell). 1: every epoch
    eval_every: int = 1
    # per-epoch run log under out/logs/ (models/runlog.py): null | csv | tensorboard
    logger: str | None = None
    # the validation score that keeps the best epoch and drives early stopping: f1 (the
    # window F1 at its best threshold; a tie goes to the lower validation loss) or auprc
    # (average precision: no threshold, so it does not jump when one validation window
    # crosses the cut; with the causal protocol's ~3 positives per onset the F1 of a
    # ~130-positive validation split moves in steps of ~1 %)
    select: str = "f1"

    def __post_init__(self) -> None:
        if self.logger not in (None, "csv", "tensorboard"):
            raise SnapfitError(
                f"train.logger must be csv, tensorboard or null, got {self.logger!r}"
            )
        if self.select not in ("f1", "auprc"):
            raise SnapfitError(f"train.select must be f1 or auprc, got {self.select!r}")
        _at_least("train", 1, epochs=self.epochs, batch_size=self.batch_size)
        _at_least("train", 1, threads=self.threads, eval_batch=self.eval_batch)
        _at_least("train", 1, eval_every=self.eval_every)
        _at_least("train", 1, max_windows=self.max_windows)
        _at_least("train", 0, patience=self.patience, focal_gamma=self.focal_gamma)
        if not self.lr > 0:
            raise SnapfitError(f"train.lr must be > 0, got {self.lr}")
        if not 0.0 <= self.focal_alpha <= 1.0:
            raise SnapfitError(f"train.focal_alpha must be in [0, 1], got {self.focal_alpha}")

    @classmethod
    def from_config(cls, node: Any) -> TrainConfig:
        return from_node(cls, node, "train")


@dataclass
class EventCfg:
    """Event metrics (streaming every test trial at stride 1)."""

    tolerance_s: float = 0.5  # an onset counts as detected by an event within this time after it
    early_s: float = 0.05  # ... or this much before it (annotation jitter)
    refractory_s: float = 1.0  # no second event within this time
    # the operating point's rule (models/operating.py): lowest p95 latency with recall >=
    # min_recall and <= max_fa_per_min false alarms per minute (issue 19's example rule)
    min_recall: float = 0.95
    max_fa_per_min: float = 1.0
    # ... chosen only from at least this many validation onsets: with 20, one miss moves
    # recall by 0.05, the size of the rule's own margin (0.95); fewer keep the window tau
    min_onsets: int = 20

    def __post_init__(self) -> None:
        _at_least("event", 0, tolerance_s=self.tolerance_s, early_s=self.early_s)
        _at_least("event", 0, refractory_s=self.refractory_s, max_fa_per_min=self.max_fa_per_min)
        _at_least("event", 1, min_onsets=self.min_onsets)
        if not 0.0 <= self.min_recall <= 1.0:
            raise SnapfitError(f"event.min_recall must be in [0, 1], got {self.min_recall}")


@dataclass
class ClickCountCfg:
    """The acoustic latch counter (``models/clickcount.py``; ``latch_counter.*``): runs
    wherever the dataset holds waveforms (``snapfit synth audio=true`` -> ``<ds>/audio``);
    scored inside the detector's snap windows, and without them (``acoustic.ungated``)."""

    mount: str = "interface"  # which contact microphone (synth writes interface, gripper)
    # 2 ms frames: about two periods of the catalog's lowest part mode (bezel, 928 Hz), so
    # a ring's frame energy does not beat with its phase; 1 ms hops: the physics step, at
    # which the interface force (the modes' excitation) changes -- finer hops add nothing
    frame_ms: float = 2.0
    hop_ms: float = 1.0
    # a click: the frame energy rises 10 dB (10x) over one frame, and stands 10 dB above
    # the trial's median frame (its background). Design choices, not fitted to a result;
    # rise_db also sets the refractory time from the part's slowest mode (module doc)
    rise_db: float = 10.0
    level_db: float = 10.0
    default_decay_ms: float = 5.0  # a part outside the catalog (no modes): assumed
    # hooks: count in the band of the part's cantilever hooks (their own f1 and loss
    # factor, conf/part beam blocks) where it has them, so that the rim's landings, which
    # ring the plate modes, are not counted; broadband: every click (module doc)
    band: str = "hooks"

    def __post_init__(self) -> None:
        _at_least("latch_counter", 0, rise_db=self.rise_db, level_db=self.level_db)
        _at_least("latch_counter", 1e-3, frame_ms=self.frame_ms, hop_ms=self.hop_ms)
        _at_least("latch_counter", 1e-3, default_decay_ms=self.default_decay_ms)
        if self.band not in ("hooks", "broadband"):
            raise SnapfitError(f"latch_counter.band must be hooks or broadband, got {self.band!r}")
        if self.mount not in ("interface", "gripper"):
            raise SnapfitError(
                f"latch_counter.mount must be interface or gripper, got {self.mount!r}"
            )


SUBSETS = ("train", "val", "test", "all")  # all: every trial, no split needed


@dataclass
class EvalConf:
    """Schema of ``conf/eval.yaml`` (its groups split/protocol are typed by their own)."""

    checkpoint: str = MISSING
    dataset: str = MISSING
    subset: str = "test"  # which part of the split to evaluate: train | val | test | all
    seed: int = 0  # negative subsampling of the segmented protocol
    out: str | None = None  # optional metrics JSON path
    curve: str | None = None  # path stem: the latency vs false-alarm curve as STEM.csv + .png
    event: EventCfg = dataclasses.field(default_factory=EventCfg)
    latch_counter: ClickCountCfg = dataclasses.field(default_factory=ClickCountCfg)
    split: Any = None
    protocol: Any = None  # null: the protocol the checkpoint was trained with

    def __post_init__(self) -> None:
        if self.subset not in SUBSETS:
            raise SnapfitError(f"subset must be one of {', '.join(SUBSETS)}, got {self.subset!r}")


# -- hyper-parameters, one dataclass per architecture (conf/model/<name>.yaml names it) -----
def _check_model(p: Any) -> None:
    for f in dataclasses.fields(p):
        v = getattr(p, f.name)
        if f.name == "dropout" and not 0.0 <= v < 1.0:
            raise SnapfitError(f"model.dropout must be in [0, 1), got {v}")
        if f.type == "int" and v < 1:
            raise SnapfitError(f"model.{f.name} must be >= 1, got {v}")


@dataclass
class _Params:
    """What every architecture has: its registry name (from the YAML) and dropout."""

    name: str = MISSING
    dropout: float = 0.2

    __post_init__ = _check_model


@dataclass
class CNN1DParams(_Params):
    """The common 1D-CNN of the sensor benchmark (paper Table III); layer sizes are ours."""

    width: int = 32
    kernel: int = 5
    head: int = 32


@dataclass
class SnapNetParams(_Params):
    """SnapNet: per-joint conv -> GRU -> attention over joints -> head (authors' defaults)."""

    d_c: int = 32  # conv channels (1 -> 32)
    kernel: int = 3  # conv kernel k
    d_h: int = 32  # GRU width
    d_att: int = 32  # attention projection width
    head: int = 64  # head 32 -> 64 -> 1


@dataclass
class RRNNParams(_Params):
    """R-RNN baseline (Cui et al. 2023), reconstructed: residual stacked GRUs."""

    width: int = 64
    layers: int = 3
    head: int = 64


@dataclass
class SVMParams:
    """SVM baseline (Doltsinis et al. 2019), reconstructed: window features + RBF SVC."""

    name: str = MISSING
    C: float = 1.0
    gamma: Any = "scale"  # sklearn's "scale" | "auto" | a float
    max_train: int = 6000  # SVC is quadratic in N: a seeded sample in the classes' proportions

    def __post_init__(self) -> None:
        if not self.C > 0:
            raise SnapfitError(f"model.C must be > 0, got {self.C}")
        _check_model(self)


@dataclass
class MiniRocketParams:
    """MiniRocket (Dempster et al. 2021): aeon's transform + a linear classifier."""

    name: str = MISSING
    n_kernels: int = 10_000  # the MiniRocket paper's default (rounded down to 84 x 119)
    max_dilations: int = 32  # the MiniRocket paper's default
    classifier: str = "ridge"  # ridge (RidgeClassifierCV, the paper's) | logistic
    # RidgeClassifierCV's alphas: the MiniRocket paper's np.logspace(-3, 3, 10)
    alphas: list[float] = dataclasses.field(
        default_factory=lambda: [10.0 ** (-3 + 6 * i / 9) for i in range(10)]
    )
    C: float = 1.0  # classifier=logistic: inverse regularisation strength (sklearn default)
    max_train: int = 6000  # N x n_kernels float64 features in memory (480 MB at 6000)

    def __post_init__(self) -> None:
        if self.classifier not in ("ridge", "logistic"):
            raise SnapfitError(
                f"model.classifier must be ridge or logistic, got {self.classifier!r}"
            )
        if not self.C > 0 or not self.alphas or min(self.alphas) <= 0:
            raise SnapfitError("model.C and every model.alphas must be > 0")
        _check_model(self)


# conf/model/<option>.yaml -> its schema (registered as model/<schema name> by snapfit.schemas)
MODEL_PARAMS: dict[str, type] = {
    "cnn1d_schema": CNN1DParams,
    "snapnet_schema": SnapNetParams,
    "rrnn_schema": RRNNParams,
    "svm_schema": SVMParams,
    "minirocket_schema": MiniRocketParams,
}


def hparam_defaults(cls: type) -> dict[str, Any]:
    """A model class's ``defaults``: its dataclass's fields but the name."""

    def default(f: dataclasses.Field) -> Any:
        no_value = f.default is dataclasses.MISSING and f.default_factory is not dataclasses.MISSING
        return f.default_factory() if no_value else f.default

    return {f.name: default(f) for f in dataclasses.fields(cls) if f.name != "name"}


def store() -> None:
    """Register these schemas in hydra's ConfigStore (``snapfit.schemas`` calls it)."""
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    cs.store(name="train_schema", node=TrainConfig)
    cs.store(name="event_schema", node=EventCfg)
    cs.store(name="latch_counter_schema", node=ClickCountCfg)
    cs.store(name="eval_schema", node=EvalConf)
    for name, params in MODEL_PARAMS.items():
        cs.store(group="model", name=name, node=params)
