"""``python -m snapfit.benchmarks.speed models [--dataset DIR] [--steps N]``

On ONE CPU thread: per-step streaming latency (p50/p99) and batch throughput of
snapnet, cnn1d, rrnn, svm and minirocket (the [tsc] extra), training time per epoch on
the dataset's training split, and how long windowing the dataset takes. Printed, never
asserted.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before torch is imported

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

MODELS = ("snapnet", "cnn1d", "rrnn", "svm", "minirocket")


def n_parameters(det) -> int:
    """Fitted numbers a model scores with: torch parameters, the SVM's support-vector
    coordinates, MiniRocket's classifier weights (its transform's biases on top)."""
    if getattr(det, "module", None) is not None:
        return sum(p.numel() for p in det.module.parameters())
    if hasattr(det, "sv"):
        return det.sv.size
    if hasattr(det, "rocket"):
        return det.w.size + 1 + det.rocket.parameters[-1].size
    return 0


DEFAULT_DATASETS = ("/tmp/snapfit-paper", "/tmp/snapfit-quick")


def pick_dataset(arg: str | None) -> Path:
    from snapfit.dataset.layout import is_dataset

    if arg:
        return Path(arg)
    for d in DEFAULT_DATASETS:
        if is_dataset(d):
            return Path(d)
    raise SystemExit(
        "no dataset found: pass --dataset DIR (e.g. snapfit synth preset=paper out=DIR)"
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m snapfit.benchmarks.speed models")
    ap.add_argument("--dataset", default=None)
    ap.add_argument("--steps", type=int, default=3000, help="streaming steps per model")
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--max-train", type=int, default=8000, help="training windows for one epoch")
    ap.add_argument(
        "--repeats", type=int, default=3, help="alternating epochs: snapnet vs the naive loop"
    )
    ap.add_argument(
        "--epoch-cpu",
        default=None,
        help="comma-separated models: CPU seconds of one paper-sized epoch each (training on "
        "<= --max-train windows + the validation pass), then exit",
    )
    args = ap.parse_args(argv)

    import torch

    torch.set_num_threads(1)
    import snapfit.models as M
    from snapfit.loaders import Protocol, SplitSpec, build_windows, split_trials, window_index
    from snapfit.loaders import open as open_dataset

    ds = open_dataset(pick_dataset(args.dataset))
    print(f"dataset {ds.path}: {len(ds)} trials, {ds.info['counts']['samples']} samples")
    print(
        f"torch {torch.__version__}, threads {torch.get_num_threads()}, "
        f"load avg {' '.join(f'{x:.2f}' for x in os.getloadavg())}"
    )
    ch = ds.modality_channels("joint_velocity")
    proto = Protocol()

    # -- windowing ------------------------------------------------------------------
    t0 = time.perf_counter()
    every = build_windows(ds, ds.trials, ch, proto)
    t_read_and_cut = time.perf_counter() - t0
    t0 = time.perf_counter()
    idx = window_index(ds.trials.reset_index(drop=True), proto, ds.sample_rate_hz)
    view = every.view  # all stride-1 windows of the whole dataset, as one strided view
    t_cut = time.perf_counter() - t0
    print(
        f"windowing: {len(idx)} segmented windows + a view of {view.shape[0]} stride-1 windows "
        f"[{view.shape[1]}x{view.shape[2]}] in {t_cut * 1e3:.1f} ms "
        f"(with reading {len(ds)} trials from Parquet: {t_read_and_cut:.2f} s)"
    )

    ids = split_trials(ds.trials, SplitSpec())
    sets = {
        k: build_windows(
            ds, ds.trials.loc[v], ch, proto, 0, args.max_train if k == "train" else None
        )
        for k, v in ids.items()
    }
    if args.epoch_cpu:
        epoch_cpu(sets, args.epoch_cpu.split(","))
        return
    trial = sets["test"].trial(int(sets["test"].trial_ids[0]))
    stream = np.resize(trial, (args.steps + proto.window, trial.shape[1]))  # repeat the trial
    batch = sets["test"].windows()[:4096]
    if len(batch) < 4096:
        batch = np.resize(batch, (4096, *batch.shape[1:]))

    print()
    print(
        f"{'model':<12}{'params':>8}{'epoch s':>9}{'train win/s':>12}{'step p50':>10}"
        f"{'step p99':>10}{'cpu p50':>9}{'cpu p99':>9}{'batch win/s':>12}   (step times in ms)"
    )
    cfg = M.TrainConfig(epochs=1, patience=1, progress=False, threads=1)
    fitted = {}
    for name in args.models.split(","):
        det = fitted[name] = M.get(name)
        t0 = time.perf_counter()
        hist = det.fit(sets["train"], sets["val"], cfg)
        epoch_s = hist[0]["train_s"] if hist else time.perf_counter() - t0
        n_params = n_parameters(det)
        sd = M.StreamingDetector(det)
        cpu = []
        for sample in stream:
            c0 = time.thread_time()
            sd.step(sample)
            cpu.append(time.thread_time() - c0)
        lat = np.asarray(sd.latencies[proto.window :]) * 1e3  # wall clock, as deployed
        cpu_ms = np.asarray(cpu[proto.window :]) * 1e3  # CPU time: without preemption
        det.predict_proba(batch[:256])  # warm-up
        t0 = time.perf_counter()
        det.predict_proba(batch)
        thr = len(batch) / (time.perf_counter() - t0)
        n_train = hist[0].get("train_windows", len(sets["train"])) if hist else len(sets["train"])
        p = np.percentile
        print(
            f"{name:<12}{n_params:>8}{epoch_s:>9.2f}{n_train / epoch_s:>12.0f}"
            f"{p(lat, 50):>10.3f}{p(lat, 99):>10.3f}{p(cpu_ms, 50):>9.3f}{p(cpu_ms, 99):>9.3f}"
            f"{thr:>12.0f}"
        )
    print(
        f"\n(one epoch = {len(sets['train'])} training windows, batch 64, Adam; svm: one SVC fit"
        f" on <= {M.get('svm').hparams['max_train']} windows; minirocket: one transform + ridge"
        f" fit on <= {M.get('minirocket').hparams['max_train']} windows, each streaming step"
        f" transforms the newest window; {args.steps} streaming steps)"
    )
    if "snapnet" in args.models.split(","):
        versus_naive(sets, cfg, args.repeats)
        streaming_side_by_side(fitted["snapnet"], stream, proto.window, args.repeats)


def versus_naive(sets: dict, cfg, repeats: int) -> None:
    """SnapNet's training epoch against the naive reference loop (benchmarks/naive.py),
    alternating so that both see the same machine load; medians and their ratio."""
    import snapfit.models as M
    from snapfit.benchmarks import naive
    from snapfit.models import gru_kernel

    train = sets["train"]
    ours, ref = [], []
    for r in range(repeats):
        det = M.get("snapnet")
        ours.append(len(train) / det.fit(train, sets["val"], cfg)[0]["train_s"])
        z = det.normalizer(train.windows())
        ref.append(naive.train_epoch(z, train.labels, seed=r)["windows_per_s"])
    mo, mr = float(np.median(ours)), float(np.median(ref))
    kernel = "fused GRU kernel" if gru_kernel.library() is not None else "nn.GRU (no kernel)"

    def runs(v: list[float]) -> str:
        return ", ".join(f"{x:.0f}" for x in v)

    print(
        f"\ntraining, {repeats} alternating epochs each, batch 64, 1 thread:\n"
        f"  snapnet ({kernel}) {mo:8.0f} windows/s  (runs: {runs(ours)})\n"
        f"  naive nn.GRU loop {mr:8.0f} windows/s  (runs: {runs(ref)})\n"
        f"  ratio {mo / mr:.2f}x   load avg {' '.join(f'{x:.2f}' for x in os.getloadavg())}"
    )
    if gru_kernel.library() is not None:
        arithmetic_ceiling(train, mo, mr)


def _median_s(f, n: int) -> float:  # noqa: ANN001
    for _ in range(3):
        f()
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def arithmetic_ceiling(train, ours: float, naive: float, rounds: int = 5) -> None:  # noqa: ANN001
    """What the arithmetic allows: SnapNet's encoder FLOPs per training window, the fused
    kernel's rate (forward + backward of one 64-window batch) and a large float32 GEMM's
    on the same thread (MKL: the practical peak of this core), in alternating rounds (the
    core's speed moves with what its sibling hyperthread runs: a GEMM read 109 and 165
    GFLOP/s in two runs a minute apart), so the windows/s a kernel running at the GEMM
    rate with nothing else in the epoch would give, and its ratio to the naive loop."""
    import torch

    import snapfit.models as M
    from snapfit.models import gru_kernel

    m = M.get("snapnet").build()
    J, T = train.view.shape[2], train.window
    F, H, K = m.conv.out_channels, m.gru.hidden_size, m.conv.kernel_size[0]
    steps = J * (T - K + 1)  # GRU steps per window: one sequence per joint
    G = 3 * H
    # per step, in multiply-adds: forward W_ih x and W_hh h (+ the conv), backward the
    # two mat-vecs back (dh, dx) and the two weight-gradient outer products
    flop = 2 * steps * (G * (F + H) + K * F + 2 * G * (F + H))
    x = torch.randn(64 * J, T)
    w = (m.gru.weight_ih_l0, m.gru.bias_ih_l0, m.gru.weight_hh_l0, m.gru.bias_hh_l0)

    def kernel_batch() -> None:
        gru_kernel._FusedConvGRU.apply(x, m.conv.weight, m.conv.bias, *w, True).sum().backward()

    a, b = torch.randn(1024, 1024), torch.randn(1024, 1024)
    rates, gemms = [], []
    for _ in range(rounds):
        rates.append(64 * flop / _median_s(kernel_batch, 10))
        gemms.append(2 * 1024**3 / _median_s(lambda: a @ b, 5))
    share = float(np.median(np.divide(rates, gemms)))
    gemm = float(np.median(gemms))
    ceiling = gemm / flop
    print(
        f"  arithmetic: {flop / 1e6:.1f} MFLOP per training window in the encoder; the fused"
        f" kernel (forward + backward of a 64-window batch) runs at {share:.0%} of a 1024^2"
        f" GEMM's rate (median of {rounds} alternating rounds; GEMM"
        f" {min(gemms) / 1e9:.0f}-{max(gemms) / 1e9:.0f} GFLOP/s); at the median GEMM rate,"
        f" with nothing else in the epoch, training would run {ceiling:.0f} windows/s ="
        f" {ceiling / naive:.2f}x the naive loop (ours: {ours / ceiling:.0%} of that)"
    )


def epoch_cpu(sets: dict, names: list[str]) -> None:
    """CPU seconds per epoch of each model as a bench job trains it (2 epochs: training
    on the capped split, then scoring the validation split), for estimating a bench's
    CPU seconds from its job mix."""
    import snapfit.models as M

    cfg = M.TrainConfig(epochs=2, patience=5, progress=False, threads=1)
    print(f"\n{'model':<24}{'cpu s/epoch':>12}{'train s':>9}   (2 epochs, 1 thread)")
    for name in names:
        det = M.get(name)
        c0 = time.process_time()
        hist = det.fit(sets["train"], sets["val"], cfg)
        cpu = (time.process_time() - c0) / len(hist)
        train_s = float(np.mean([h["train_s"] for h in hist]))
        print(f"{name:<24}{cpu:>12.2f}{train_s:>9.2f}")
    print(f"load avg {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def streaming_side_by_side(det, stream: np.ndarray, window: int, blocks: int) -> None:
    """SnapNet's streaming step with the fused kernel and with nn.GRU (the kernel switched
    off as SNAPFIT_FUSED_GRU=0 does), in alternating blocks of the same samples: the
    row streamer (SnapNetRowStreamer: one row of input projections per sample, the
    kernel's recurrence over the newest window; deployed where the kernel runs), the
    incremental numpy streamer (SnapNetStreamer, which never calls the kernel; deployed
    without it) and full-window rescoring (BufferStreamer: the batch model on the last
    window). p50/p99 of wall-clock and CPU time per step, in ms."""
    import snapfit.models as M
    from snapfit.models import gru_kernel
    from snapfit.models.base import BufferStreamer
    from snapfit.models.snapnet import SnapNetRowStreamer, SnapNetStreamer

    kernel_on = gru_kernel.library
    modes = {
        "row streamer (deployed with the kernel)": ("rows", True),
        "incremental streamer (deployed without)": ("incremental", False),
        "window rescoring, fused kernel": ("rescore", True),
        "window rescoring, nn.GRU (kernel off)": ("rescore", False),
    }
    cores = {"rows": SnapNetRowStreamer, "incremental": SnapNetStreamer, "rescore": BufferStreamer}
    wall: dict[str, list] = {k: [] for k in modes}
    cpu: dict[str, list] = {k: [] for k in modes}
    steps = stream[: min(len(stream), 1000 + window)]
    try:
        for _ in range(blocks):
            for name, (kind, fused) in modes.items():
                gru_kernel.library = kernel_on if fused else (lambda: None)
                sd = M.StreamingDetector(det)
                sd._core = cores[kind](det)
                block = []
                for sample in steps:
                    c0 = time.thread_time()
                    sd.step(sample)
                    block.append(time.thread_time() - c0)
                wall[name] += sd.latencies[window:]  # from the first full window on
                cpu[name] += block[window:]
    finally:
        gru_kernel.library = kernel_on
    p = np.percentile
    print(
        f"\nstreaming step side by side, {blocks} alternating blocks of "
        f"{len(steps) - window} steps:"
    )
    print(f"  {'':<44}{'p50 wall':>9}{'p99 wall':>9}{'p50 cpu':>9}{'p99 cpu':>9}   (ms)")
    for name in modes:
        w, c = np.asarray(wall[name]) * 1e3, np.asarray(cpu[name]) * 1e3
        print(f"  {name:<44}{p(w, 50):>9.3f}{p(w, 99):>9.3f}{p(c, 50):>9.3f}{p(c, 99):>9.3f}")
    print(f"  load avg {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
