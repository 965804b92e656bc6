"""Sharded ``snapfit synth``: K hydra jobs through the configured launcher, then one merge.

    snapfit synth preset=paper n_trials=20000 shards=16 out=DIR \\
        hydra/launcher=submitit_slurm hydra.launcher.partition=cpu \\
        hydra.launcher.cpus_per_task=8 workers=8 hydra.launcher.timeout_min=600

Job ``k`` synthesises the contiguous trial range ``[k*n//K, (k+1)*n//K)`` (``first_trial=``,
``n_trials=``) into ``<out parent>/.<out name>.shards/<config hash>/shard-KKK/``. Trial ``i`` is
drawn from ``default_rng([seed, i])`` whatever the range, so it is the trial the unsharded
run makes, sample for sample. Hydra's launcher (``hydra/launcher``, composed from the command
line like any hydra app's) runs the jobs: ``basic`` (default) one after another in this
process, each with ``workers`` processes, as an unsharded run would; ``joblib`` in local
processes; ``submitit_local`` one process per job started by submitit; ``submitit_slurm`` a
SLURM job array (the stage must be on a filesystem the nodes share: it sits next to out=).
Hydra's job dirs and submitit's logs go to the stage's ``jobs/``.

Then :func:`snapfit.dataset.merge.merge` moves the shards' data files into out= (nothing is
re-encoded), writes new metadata with the splits drawn over all trials (the unsharded run's
splits) and a provenance record listing the shards; the stage is removed
(``keep_work=true`` keeps the job logs). A failed or killed run, rerun with the same command,
skips the shards whose dataset is complete and resumes the others from their own caches.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import re
import shutil
import time
from pathlib import Path

from omegaconf import DictConfig

from snapfit.dataset.layout import is_dataset
from snapfit.errors import SnapfitError
from snapfit.synth.app import PLAN_KEYS, check_options, plan_hash, resolve_options

CONFIG = "synth"
#: the keys each job sets itself (the user's other overrides reach every job unchanged)
JOB_KEYS = ("out", "first_trial", "n_trials", "shards", "plots", "keep_work")
_PLAIN = re.compile(r"^[A-Za-z0-9_./~+@:-]+$")


def ranges(first: int, n: int, shards: int) -> list[tuple[int, int]]:
    """Contiguous [lo, hi) trial-id ranges, sizes differing by at most one."""
    return [(first + k * n // shards, first + (k + 1) * n // shards) for k in range(shards)]


def shard_job(cfg: DictConfig) -> str:
    """The task function every launched job runs (pickled by reference: a module function)."""
    from snapfit.synth.app import synthesize

    return str(synthesize(cfg, cfg.out))


def main(cfg: DictConfig) -> None:
    """``snapfit synth``: one process (``synth.app.main``), or ``shards>1`` jobs and a merge."""
    from snapfit.synth.app import main as synth_main

    if int(cfg.get("shards") or 1) > 1:
        synthesize_sharded(cfg)
    else:
        synth_main(cfg)


def synthesize_sharded(cfg: DictConfig) -> Path:
    """``snapfit synth shards=K ...`` (from ``main``, inside the hydra app)."""
    from hydra.core.hydra_config import HydraConfig

    hc = HydraConfig.get()
    return run_shards(cfg, list(hc.overrides.task), list(hc.overrides.hydra))


def run_shards(cfg: DictConfig, task_overrides: list[str], hydra_overrides: list[str]) -> Path:
    """Launch the shard jobs for the composed ``cfg`` (its command line: ``task_overrides``,
    ``hydra_overrides``), merge them into ``cfg.out``; return its path."""
    t0 = time.perf_counter()
    out = Path(str(cfg.out)).absolute()
    opts = resolve_options(cfg, out)
    check_options(opts, out)
    if out.exists() and any(out.iterdir()):
        raise SnapfitError("is not empty; a sharded synth needs an absent or empty out=", out)
    k, n, first = int(opts["shards"]), int(opts["n_trials"]), int(opts["first_trial"])
    digest = hashlib.sha256(f"{plan_hash(opts)}/{k}".encode()).hexdigest()[:16]
    stage = out.parent / f".{out.name}.shards" / digest
    dirs = [stage / f"shard-{i:03d}" for i in range(k)]
    spans = ranges(first, n, k)
    todo = [i for i in range(k) if not is_dataset(dirs[i])]
    stage.mkdir(parents=True, exist_ok=True)
    jobs = stage / "jobs"
    base = [o for o in task_overrides if _key(o) not in JOB_KEYS]
    job_overrides = [
        [
            *base,
            f"out={_quote(dirs[i])}",
            f"first_trial={spans[i][0]}",
            f"n_trials={spans[i][1] - spans[i][0]}",
            "shards=1",
            "plots=false",
            "keep_work=false",
        ]
        for i in todo
    ]
    launcher_name = "none (every shard was done)"
    if todo:
        hydra_args = [*hydra_overrides, f"hydra.sweep.dir={_quote(jobs)}"]
        launcher_name = _launch(hydra_args, task_overrides, job_overrides, todo, spans, jobs)
    t_sim = time.perf_counter() - t0
    from snapfit.dataset.merge import merge

    record = {
        "generator": "snapfit synth",
        "config": {key: opts.get(key) for key in PLAN_KEYS if key != "sensor"},
        "sensor": opts.get("sensor"),
        "shards": {"count": k, "launcher": launcher_name, "trial_ranges": spans},
    }
    info = merge(dirs, out, mode="move", splits="reassign", provenance=record, allow_empty_out=True)
    if opts.get("plots"):
        from snapfit.dataset.plots import make_plots

        make_plots(out, out / "plots")
    if not opts.get("keep_work"):
        shutil.rmtree(stage, ignore_errors=True)
        with contextlib.suppress(OSError):
            stage.parent.rmdir()  # only if no other config's stage is there
    wall = time.perf_counter() - t0
    c = info["counts"]
    print(
        f"wrote {c['trials']} trials to {out} from {k} shards ({len(todo)} run now, launcher "
        f"{launcher_name}): {t_sim:.1f} s simulating, {wall:.1f} s in all, "
        f"{c['trials'] / wall:.2f} trials/s"
    )
    print("outcomes: " + ", ".join(f"{o}={v}" for o, v in c["by_outcome"].items()))
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return out


def _launch(hydra_overrides, task_overrides, job_overrides, todo, spans, jobs: Path) -> str:
    """Run the jobs through the launcher the command line composed; raise on a failure."""
    from hydra._internal.callbacks import Callbacks
    from hydra._internal.config_loader_impl import ConfigLoaderImpl
    from hydra._internal.utils import create_config_search_path
    from hydra.core.plugins import Plugins
    from hydra.core.utils import JobStatus
    from hydra.types import HydraContext, RunMode

    # the loader hydra.main builds for `pkg://snapfit.conf`; jobs compose with it (and it
    # travels to submitit's processes with the pickled launcher)
    loader = ConfigLoaderImpl(config_search_path=create_config_search_path("pkg://snapfit.conf"))
    master = loader.load_configuration(
        config_name=CONFIG, overrides=hydra_overrides + task_overrides, run_mode=RunMode.MULTIRUN
    )
    name = str(master.hydra.launcher.get("_target_", "?")).rsplit(".", 1)[-1]
    launcher = Plugins.instance().instantiate_launcher(
        hydra_context=HydraContext(config_loader=loader, callbacks=Callbacks(master)),
        task_function=shard_job,
        config=master,
    )
    try:
        rets = launcher.launch(job_overrides, initial_job_idx=0)
    except SnapfitError:
        raise
    except Exception as e:  # submitit: a job that died (killed, timed out, out of memory)
        msg = str(e).strip().splitlines()
        raise SnapfitError(
            f"a shard job failed ({msg[-1] if msg else type(e).__name__}); logs under "
            f"{jobs}; rerun the same command to resume"
        ) from None
    for i, ret in zip(todo, rets, strict=True):
        if ret.status == JobStatus.COMPLETED:
            continue
        try:
            ret.return_value  # noqa: B018  (re-raises the job's exception)
            why = f"status {ret.status.name}"
        except Exception as e:
            why = (str(e).strip().splitlines() or [type(e).__name__])[0]
        lo, hi = spans[i]
        raise SnapfitError(
            f"shard {i} (trials {lo}..{hi - 1}) failed: {why}; rerun the same command to resume"
        )
    return name


def _key(override: str) -> str:
    from hydra.core.override_parser.overrides_parser import OverridesParser

    return OverridesParser.create().parse_override(override).key_or_group


def _quote(path: Path) -> str:
    s = str(path)
    if _PLAIN.match(s):
        return s
    if "'" in s or "\\" in s:
        raise SnapfitError("a sharded synth cannot pass this path to its jobs (a quote)", path)
    return f"'{s}'"
