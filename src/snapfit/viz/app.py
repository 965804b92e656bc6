"""``snapfit viz``: dataset trials (optionally with a detector) or a closed-loop episode -> rerun.

snapfit viz dataset=DIR trial=12 out=trial12.rrd
snapfit viz dataset=DIR trial=[3,7] out=two.rrd                     # one recording per trial
snapfit viz dataset=DIR filter.part=usb_c filter.outcome=jam out=jams.rrd
snapfit viz dataset=DIR trial=12 checkpoint=CKPT spawn=true
snapfit viz episode=EPISODE_DIR out=episode.rrd
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from functools import partial
from typing import Any

import rerun as rr
from omegaconf import DictConfig, ListConfig, OmegaConf

from snapfit.dataset.guard import check_out_file
from snapfit.dataset.reader import Dataset
from snapfit.errors import SnapfitError
from snapfit.viz.blueprint import episode_blueprint, trial_blueprint
from snapfit.viz.rrd import RecordingJob, spawn, write_rrd
from snapfit.viz.trials import log_trial


def parse_trial_ids(value: Any) -> list[int] | None:
    """``12``, ``[3,7]``, ``'3,7'`` -> ids; ``None`` or ``'all'`` -> None (no id filter)."""
    if value is None:
        return None
    if isinstance(value, ListConfig | list | tuple):
        items = list(value)
    elif isinstance(value, str):
        if value.strip().lower() == "all":
            return None
        items = [s for s in value.replace(" ", "").split(",") if s]
    else:
        items = [value]
    try:
        return [int(x) for x in items]
    except (TypeError, ValueError):
        raise SnapfitError(f"trial must be an id, a list of ids or 'all', got {value!r}") from None


def select_trials(dataset: Dataset, cfg: DictConfig) -> list[int]:
    given = cfg.get("filter") or {}
    filters = {k: v for k, v in given.items() if v is not None}
    filters = {k: list(v) if isinstance(v, ListConfig) else v for k, v in filters.items()}
    ids = parse_trial_ids(cfg.get("trial"))
    if not filters and cfg.get("trial") is None:
        raise SnapfitError(
            "say which trials to show: trial=ID, trial=[ID1,ID2], trial=all "
            f"or a filter ({', '.join(f'filter.{k}=...' for k in given)})"
        )
    unknown = sorted(set(ids or []) - set(dataset.trials.index))
    if unknown:
        raise SnapfitError(f"no trial(s) {unknown} in this dataset", dataset.path)
    selected = dataset.select(**filters)
    chosen = selected.index.tolist() if ids is None else [i for i in ids if i in selected.index]
    if not chosen:
        raise SnapfitError(f"no trial matches trial={cfg.get('trial')} {filters}", dataset.path)
    return [int(i) for i in chosen]


def trial_jobs(dataset: Dataset, ids: list[int], detector: Any | None) -> Iterator[RecordingJob]:
    def log(rec: rr.RecordingStream, trial_id: int) -> None:
        t, table, meta = log_trial(rec, dataset, trial_id)
        if detector is not None:
            from snapfit.viz.predictions import log_prediction, stream_detector

            log_prediction(rec, stream_detector(detector, t, table), meta)

    for trial_id in ids:
        row = dataset.trials.loc[trial_id]
        name = f"trial {trial_id} · {row['part']} · {row['robot']} · {row['outcome']}"
        yield RecordingJob(f"trial-{trial_id}", name, partial(log, trial_id=trial_id))


def _emit(cfg: DictConfig, jobs: Iterator[RecordingJob], blueprint: Any, what: str) -> None:
    t0 = time.perf_counter()
    if cfg.spawn:
        n = spawn(jobs, blueprint, int(cfg.port))
        print(f"sent {n} {what} recording(s) to the rerun viewer")
    else:
        n = write_rrd(jobs, cfg.out, blueprint)
        dt = time.perf_counter() - t0
        print(f"wrote {cfg.out}: {n} {what} recording(s) in {dt:.2f} s")


def main(cfg: DictConfig) -> None:
    OmegaConf.set_readonly(cfg, True)
    if cfg.get("out") and not cfg.get("spawn"):
        check_out_file(str(cfg.out))  # before the recording is built
    if cfg.get("episode") is not None:
        if cfg.get("dataset") is not None:
            raise SnapfitError("give either dataset=... or episode=..., not both")
        from snapfit.viz.episodes import episode_job

        job, ep = episode_job(cfg.episode)
        _emit(cfg, iter([job]), episode_blueprint(bool(ep.series)), "episode")
        return
    if cfg.get("dataset") is None:
        raise SnapfitError("give dataset=DIR (with trial=ID) or episode=PATH")
    dataset = Dataset(cfg.dataset)
    ids = select_trials(dataset, cfg)
    detector = None
    if cfg.get("checkpoint") is not None:
        from snapfit.viz.predictions import load_detector

        detector = load_detector(cfg.checkpoint)
    blueprint = trial_blueprint(
        dataset.channels, with_detector=detector is not None, several=len(ids) > 1
    )
    _emit(cfg, trial_jobs(dataset, ids, detector), blueprint, "trial")
