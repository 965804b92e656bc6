"""``python -m snapfit.benchmarks.speed <area>`` — speed figures printed, not asserted.

Areas: sim (issue 3), models (issue 4), viz, closedloop, loader. Each area is a
module ``snapfit.benchmarks.speed_<area>`` with a ``main(argv)``.
"""

from __future__ import annotations

import importlib
import sys

AREAS = ("sim", "models", "loader", "viz", "closedloop")


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in AREAS:
        print(f"usage: python -m snapfit.benchmarks.speed {{{','.join(AREAS)}}} [args]")
        sys.exit(2)
    importlib.import_module(f"snapfit.benchmarks.speed_{argv[0]}").main(argv[1:])


if __name__ == "__main__":
    main()
