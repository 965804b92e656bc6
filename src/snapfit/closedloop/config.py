"""The closed loop's config: the hydra schema of ``conf/closedloop.yaml`` and its groups.

Every value is written once. The YAML holds what only the command uses (trials, seed,
controller and detector options, the part catalog entry); the dataclasses the Python API
also builds (``DSParams``, ``VICParams``, ``Layout``) hold their own defaults, and the YAML
does not repeat them. Hydra checks types when it composes; ``__post_init__`` checks ranges
when ``snapfit.app`` turns the composed config into these objects (still before any work).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from omegaconf import DictConfig, OmegaConf

from snapfit.errors import SnapfitError
from snapfit.sim.ds import DSParams
from snapfit.sim.layout import Layout
from snapfit.sim.part_catalog import part_from_dict
from snapfit.sim.parts import PartSpec
from snapfit.sim.vic import VICParams

CONTROLLERS = ("position", "impedance", "vic", "vic_staged")
DETECTORS = ("oracle", "none", "checkpoint")
GATES = ("phase3", "approach")


def _positive(owner: str, **values: float | None) -> None:
    for k, v in values.items():
        if v is not None and not v > 0:
            raise SnapfitError(f"{owner}.{k} must be > 0, got {v}")


def _non_negative(owner: str, **values: float | None) -> None:
    for k, v in values.items():
        if v is not None and v < 0:
            raise SnapfitError(f"{owner}.{k} must be >= 0, got {v}")


@dataclass
class ControllerCfg:
    """``conf/controller/<name>.yaml``."""

    name: str
    k_trans: float  # N/m, all three translational axes of both arms
    k_rot: float  # N m/rad
    d_rot: float  # N m s/rad
    staged_timeout_s: float | None = None  # vic_staged: a missed latch's time-out (s)

    def __post_init__(self) -> None:
        if self.name not in CONTROLLERS:
            raise SnapfitError(f"controller must be one of {CONTROLLERS}, got {self.name!r}")
        _positive("controller", k_trans=self.k_trans, k_rot=self.k_rot, d_rot=self.d_rot)
        _positive("controller", staged_timeout_s=self.staged_timeout_s)
        if self.name == "vic_staged" and self.staged_timeout_s is None:
            raise SnapfitError("controller=vic_staged needs controller.staged_timeout_s")


@dataclass
class DetectorCfg:
    """``conf/detector/<name>.yaml``; fields an option does not use stay None."""

    name: str
    label: str  # how tables call it (snapnet, cnn1d ...)
    tolerance_s: float  # a detection later than onset + this is a miss
    # Gate (paper, Discussion: restrict detection to the final insertion / mating region):
    # "phase3" = the whole insertion phase; "approach" = in phase 3 once arm 2 has moved to
    # within gate_mm of where the plan expects contact (its own state and plan only).
    gate: str
    gate_mm: float
    delay_ms: float | None = None  # oracle: true onset + this delay
    path: str | None = None  # checkpoint directory (or a train out dir holding checkpoint/)
    refractory_s: float | None = None  # checkpoint: no second event within this time
    threshold: float | None = None  # alarm threshold on p (None: the checkpoint's own tau)

    def __post_init__(self) -> None:
        if self.name not in DETECTORS:
            raise SnapfitError(f"detector must be one of {DETECTORS} (or a checkpoint preset)")
        if self.gate not in GATES:
            raise SnapfitError(f"detector.gate must be phase3 or approach, got {self.gate!r}")
        _non_negative("detector", tolerance_s=self.tolerance_s, gate_mm=self.gate_mm)
        _non_negative("detector", delay_ms=self.delay_ms, refractory_s=self.refractory_s)
        if self.threshold is not None and not 0.0 <= self.threshold <= 1.0:
            raise SnapfitError(f"detector.threshold must be in [0, 1], got {self.threshold}")


@dataclass
class EpisodeCfg:
    settle_s: float  # keep simulating this long after the insertion ends / VIC triggers
    phase3_timeout_s: float  # insertion phase longer than this: stuck (no snap)
    hold_lock_mm: float  # arm 1 stops converging this far before the planned contact
    max_s: float

    def __post_init__(self) -> None:
        _positive("episode", phase3_timeout_s=self.phase3_timeout_s, max_s=self.max_s)
        _non_negative("episode", settle_s=self.settle_s, hold_lock_mm=self.hold_lock_mm)


@dataclass
class ClosedLoopConf:
    """Schema of ``conf/closedloop.yaml`` (registered as ``closedloop_schema``)."""

    controller: ControllerCfg
    detector: DetectorCfg
    # conf/part/<name>.yaml as it was composed, ``part.*`` overrides included; it becomes
    # the simulated PartSpec (``part_catalog.part_from_dict`` checks it)
    part: dict[str, Any]
    trials: int
    seed: int
    workers: int
    out: str
    save_episodes: bool
    plots: bool
    misalignment_mm: float
    depth_error_mm: float
    tilt_error_mrad: float
    robots: list[str]
    episode: EpisodeCfg
    ds: DSParams = field(default_factory=DSParams)
    vic: VICParams = field(default_factory=VICParams)
    layout: Layout = field(default_factory=Layout)
    # a new snapfit/1 dataset of this job's episodes (closedloop/loopdata.py); None: none
    save_dataset: str | None = None
    save_dataset_onsets: str = "label"  # its snap_times: label | snap_through (loopdata.ONSETS)

    def __post_init__(self) -> None:
        if self.save_dataset is not None and not self.save_episodes:
            raise SnapfitError("save_dataset= records the episodes: it needs save_episodes=true")
        if self.save_dataset_onsets not in ("label", "snap_through"):
            got = self.save_dataset_onsets
            raise SnapfitError(f"save_dataset_onsets must be label or snap_through, got {got!r}")
        if self.trials < 1:
            raise SnapfitError(f"trials must be >= 1, got {self.trials}")
        if self.workers < 1:
            raise SnapfitError(f"workers must be >= 1, got {self.workers}")
        _non_negative(
            "closedloop",
            misalignment_mm=self.misalignment_mm,
            depth_error_mm=self.depth_error_mm,
            tilt_error_mrad=self.tilt_error_mrad,
        )
        if len(self.robots) != 2:
            raise SnapfitError(f"robots must name two arms (holding, inserting), got {self.robots}")
        part_spec(self.part)  # a bad part value fails here, at compose time


def part_spec(part: dict[str, Any]) -> PartSpec:
    try:
        return part_from_dict(part)
    except (KeyError, TypeError, ValueError) as e:
        raise SnapfitError(f"part {part.get('name')!r}: bad value ({e})") from None


@dataclass
class TrialCfg:
    """What one trial needs, resolved (the part as the simulated PartSpec)."""

    part: str
    controller: ControllerCfg
    detector: DetectorCfg
    ds: DSParams
    vic: VICParams
    layout: Layout
    misalignment_mm: float
    seed: int
    depth_error_mm: float  # axial perception error: uniform in +- this (mm)
    tilt_error_mrad: float  # perception error of the mate's axis: Gaussian sd per axis
    robots: tuple[str, str]
    settle_s: float
    phase3_timeout_s: float
    hold_lock_mm: float  # arm 1 stops converging this far before the planned contact
    max_s: float
    part_spec: PartSpec  # the catalog entry with this run's ``part.*`` overrides


def load_conf(cfg: DictConfig | ClosedLoopConf) -> ClosedLoopConf:
    """The composed config as the schema's objects (ranges checked)."""
    if isinstance(cfg, ClosedLoopConf):
        return cfg
    mine = OmegaConf.masked_copy(cfg, [k for k in ClosedLoopConf.__dataclass_fields__ if k in cfg])
    node = OmegaConf.merge(OmegaConf.structured(ClosedLoopConf), mine)
    try:
        return OmegaConf.to_object(node)  # type: ignore[return-value]
    except ValueError as e:  # a range check of DSParams / VICParams
        raise SnapfitError(f"bad closedloop config: {e}") from None


def trial_cfg(cfg: DictConfig | ClosedLoopConf) -> TrialCfg:
    c = load_conf(cfg)
    e = c.episode
    spec = part_spec(c.part)
    return TrialCfg(
        part=spec.name,
        controller=c.controller,
        detector=c.detector,
        ds=c.ds,
        vic=c.vic,
        layout=c.layout,
        misalignment_mm=c.misalignment_mm,
        seed=c.seed,
        depth_error_mm=c.depth_error_mm,
        tilt_error_mrad=c.tilt_error_mrad,
        robots=(c.robots[0], c.robots[1]),
        settle_s=e.settle_s,
        phase3_timeout_s=e.phase3_timeout_s,
        hold_lock_mm=e.hold_lock_mm,
        max_s=e.max_s,
        part_spec=spec,
    )


def cfg_doc(c: TrialCfg) -> dict[str, Any]:
    """The resolved trial config (the part constants it ran with included)."""
    return asdict(c)


def store() -> None:
    """Register this schema in hydra's ConfigStore (``snapfit.schemas`` calls it)."""
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(name="closedloop_schema", node=ClosedLoopConf)
