"""SnapNet's encoder through the fused GRU kernel against nn.GRU on this CPU (s31).

    python docs/measurements/gru_tiles/batch_ms.py [ROUNDS]

One thread, random inputs: per 64-window batch [64, 50, 7], forward + autograd backward
in training mode, and per 128-window scoring batch, forward in inference mode; the
kernel and nn.GRU alternate for ROUNDS rounds (default 3) of 10 batches each and the
median ms of each is printed, with the CPU's model name. Run at 792fb07 (AVX-512 tiles
on every target) and after it to see what the target-sized tiles change on an AVX2 CPU.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

import torch

import snapfit.models as M
from snapfit.models import gru_kernel


def _ms(fn, n: int = 10) -> float:  # noqa: ANN001
    t = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t) / n * 1e3


def main(rounds: int) -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    det = M.get("snapnet")
    det.channels, det.window = [f"q{i}" for i in range(7)], 50
    m = det.build()
    x, xs = torch.randn(64, 50, 7), torch.randn(128, 50, 7)

    def train() -> None:
        m.train()
        m(x).sum().backward()

    @torch.inference_mode()
    def score() -> None:
        m.eval()
        m(xs)

    lib = gru_kernel.library()
    res: dict[str, list[float]] = {}
    for _ in range(rounds):
        for name, on in (("fused kernel", True), ("nn.GRU", False)):
            _set(on)
            res.setdefault(f"{name} train", []).append(_ms(train))
            res.setdefault(f"{name} score", []).append(_ms(score))
    _set(True)
    cpu = next(
        (
            ln.split(":", 1)[1].strip()
            for ln in Path("/proc/cpuinfo").read_text().splitlines()
            if ln.startswith("model name")
        ),
        "?",
    )
    print(f"cpu: {cpu}; kernel library: {lib}")
    for k, v in res.items():
        print(
            f"  {k:22s} {statistics.median(v):8.1f} ms per batch (runs: "
            + ", ".join(f"{a:.1f}" for a in v)
            + ")"
        )


def _set(on: bool) -> None:
    """The kernel on, or off (nn.GRU runs), for every later call."""
    os.environ["SNAPFIT_FUSED_GRU"] = "1" if on else "0"
    gru_kernel.library.cache_clear()


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
