"""Worker processes for the concurrency tests: imported once, then told what to do.

``serve``: read JSON commands on stdin ({"path", "start", "n", "at"}), sleep until
``at`` (CLOCK_MONOTONIC, shared by all processes), append ``n`` fixture trials
starting at id ``start``, answer one JSON line: {"ok": true} or {"ok": false, "error"}.
``loop PATH BASE SECONDS``: append 2 trials at a time until SECONDS have passed;
print the committed ids. ``read PATH SECONDS``: validate and open in a loop; print
the number of checks, or the first error.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1]))

from snapfit.dataset import Dataset, validate, write_dataset  # noqa: E402
from snapfit.errors import SnapfitError  # noqa: E402
from trialgen import channels, fixture_trial  # noqa: E402


def trials(start: int, n: int) -> list:
    return [fixture_trial(i, n=120) for i in range(start, start + n)]


def serve() -> None:
    for line in sys.stdin:
        cmd = json.loads(line)
        time.sleep(max(0.0, cmd["at"] - time.monotonic()))
        try:
            write_dataset(cmd["path"], trials(cmd["start"], cmd["n"]), channels())
            out = {"ok": True}
        except SnapfitError as e:
            out = {"ok": False, "error": str(e)}
        print(json.dumps(out), flush=True)


def loop(path: str, base: int, seconds: float) -> None:
    done: list[int] = []
    end = time.monotonic() + seconds
    k = base
    while time.monotonic() < end:
        write_dataset(path, trials(k, 2), channels())
        done += [k, k + 1]
        k += 2
    print(json.dumps(done))


def read(path: str, seconds: float) -> None:
    end = time.monotonic() + seconds
    checks = 0
    while time.monotonic() < end:
        validate(path)
        ds = Dataset(path)
        # info.json and trials.parquet of one generation, never a mix
        assert len(ds.trials) == ds.info["counts"]["trials"], "meta generations mixed"
        tid = int(ds.trials.index[-1])
        t, _, _ = ds.read_arrays(tid)
        assert len(t) == int(ds.trials.loc[tid, "n_samples"])
        checks += 1
        time.sleep(0.02)
    print(json.dumps({"checks": checks}))


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "serve":
        serve()
    elif mode == "loop":
        loop(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]))
    else:
        read(sys.argv[2], float(sys.argv[3]))
