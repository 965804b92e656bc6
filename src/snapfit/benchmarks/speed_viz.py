"""``python -m snapfit.benchmarks.speed viz [--dataset DIR] [--limit N]``.

Prints how long ``snapfit viz`` takes to log a whole dataset (default: the
paper-scale one at /tmp/snapfit-paper) into one .rrd, one recording per trial,
split into reading + columnar logging and rerun's merge of the per-trial stores.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

from snapfit.dataset.layout import is_dataset
from snapfit.dataset.reader import Dataset
from snapfit.viz.app import trial_jobs
from snapfit.viz.blueprint import trial_blueprint
from snapfit.viz.rrd import write_rrd

PAPER_DATASET = "/tmp/snapfit-paper"


def _cpu_s() -> float:
    me, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m snapfit.benchmarks.speed viz")
    ap.add_argument("--dataset", default=PAPER_DATASET, help="dataset directory")
    ap.add_argument("--limit", type=int, default=None, help="only the first N trials")
    args = ap.parse_args(argv)
    if not is_dataset(args.dataset):
        print(
            f"no dataset at {args.dataset}: make one with "
            f"`snapfit synth preset=paper out={args.dataset}` or pass --dataset DIR",
            file=sys.stderr,
        )
        sys.exit(2)
    ds = Dataset(args.dataset)
    ids = [int(i) for i in ds.trials.index[: args.limit]]
    samples = int(ds.trials.loc[ids, "n_samples"].sum())
    with tempfile.TemporaryDirectory(prefix="speed_viz_") as tmp:
        out = Path(tmp) / "all.rrd"
        timings: dict[str, float] = {}
        cpu0, t0 = _cpu_s(), time.perf_counter()
        n = write_rrd(
            trial_jobs(ds, ids, None), out, trial_blueprint(ds.channels, several=True), timings
        )
        total, cpu = time.perf_counter() - t0, _cpu_s() - cpu0
        size_mb = out.stat().st_size / 1e6
    print(
        f"viz: logged {n} trials ({samples} samples x {len(ds.channels)} channels) of "
        f"{args.dataset} into one .rrd in {total:.2f} s "
        f"(read+log {timings['log_s']:.2f} s, rerun merge {timings['merge_s']:.2f} s; "
        f"{n / total:.0f} trials/s, {samples * len(ds.channels) / total / 1e6:.2f} M values/s, "
        f"{size_mb:.1f} MB)"
    )
    # wall time depends on what else runs; CPU time (ours + rerun's threads + the merge
    # subprocess) does not, so print both and the load they ran under
    print(
        f"viz: CPU {cpu:.2f} s for {n} trials; load average {os.getloadavg()[0]:.1f} "
        f"on {os.cpu_count()} cores"
    )


if __name__ == "__main__":
    main()
