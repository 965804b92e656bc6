"""``python -m snapfit.benchmarks.speed sim [--steps N] [--no-paper]``

Prints, in one run: microseconds per bare ``mj_step`` vs per controlled step (impedance
controller + snap law + logging, i.e. the data-collection loop), the real-time factor,
and trials/s of the paper preset on 2 processes (with the machine's load average, since
the machine may be shared). Numbers are printed, never asserted.

Per-step costs are CPU time of this process (``time.process_time``), min over alternating
rounds, so that other jobs on a shared machine inflate them as little as possible.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import mujoco


def _bare(robot: str, steps: int) -> float:
    from snapfit.sim.world import build_world

    w = build_world(robot, "marker_cap", "insert")
    d = mujoco.MjData(w.model)
    d.qpos[: w.robot.n_joints] = w.q_ready
    mujoco.mj_forward(w.model, d)
    t = time.process_time()
    for _ in range(steps):
        mujoco.mj_step(w.model, d)
    return (time.process_time() - t) / steps * 1e6


def _controlled(robot: str, rep: int) -> tuple[float, int]:
    """us per physics step of a whole simulated trial (controller + law + logging)."""
    from snapfit.sim.collect import TrialSpec, simulate

    t = time.process_time()
    log, _, _ = simulate(TrialSpec(trial_id=rep, robot=robot, speed_mm_s=50.0))
    return (time.process_time() - t) / log.n * 1e6, log.n


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m snapfit.benchmarks.speed sim")
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--no-paper", action="store_true", help="skip the paper-preset run")
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    for robot in ("fr3", "heal"):
        _controlled(robot, 0)  # warm the model cache
        bares, ctls = [], []
        for rep in range(5):  # alternate, so both see the same machine load
            bares.append(_bare(robot, args.steps))
            c, n = _controlled(robot, rep)
            ctls.append(c)
        bare, ctl = min(bares), min(ctls)
        print(
            f"{robot}: bare mj_step {bare:6.1f} us | controlled step {ctl:6.1f} us "
            f"(x{ctl / bare:.2f}) | real-time factor {1e3 / ctl:5.1f} "
            f"(1 ms physics steps, trial of {n} steps)"
        )
    if args.no_paper:
        return
    from snapfit.synth import synthesize

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "paper"
        t = time.perf_counter()
        synthesize({"n_trials": 500, "workers": 2, "shard_size": 20, "progress": False}, out)
        wall = time.perf_counter() - t
    print(
        f"paper preset: 500 trials on 2 processes in {wall:.1f} s wall "
        f"= {500 / wall:.1f} trials/s | load average after: "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} | cpus {os.cpu_count()}"
    )


if __name__ == "__main__":
    main()
