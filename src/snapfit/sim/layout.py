"""The bimanual work cell's geometry: the single source of its values (``layout.*`` in
``snapfit closedloop`` overrides them; ``conf/closedloop.yaml`` does not repeat them)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


def _xyz(*v: float) -> Any:
    """A mutable [x, y, z] default (hydra overrides write into it)."""
    return field(default_factory=lambda: list(v))


@dataclass
class Layout:
    """Work cell (m, world); assumed bench layout, arms facing each other."""

    base_hold: list[float] = _xyz(0.0, 0.0, 0.0)
    # The Heal-like arm stands on a 0.30 m pedestal (assumed, a common bench riser): on the
    # floor its wrist pitch at the assembly is -0.42 rad, near its spherical wrist's
    # singularity (0), the smallest singular value of J is 0.088, and any ~0.1 N m of
    # residual joint torque reads as ~20-30 mrad of tool tilt whatever k_rot is; raised,
    # the wrist pitch is -1.25 rad and sigma_min 0.21 (measured, tests/sim/test_tracking.py)
    base_insert: list[float] = _xyz(1.1, 0.0, 0.3)
    # arm 1's tool tip while it holds the mate (p1^(3) = p1^(4)); at z = 0.40 the FR3 cannot
    # point its tool at arm 2 (IK fails)
    assembly: list[float] = _xyz(0.52, 0.0, 0.50)
    rest_hold: list[float] = _xyz(0.40, -0.12, 0.48)  # p1^(1)
    rest_insert: list[float] = _xyz(0.72, 0.12, 0.48)  # p2^(1)
    fixture_hold: list[float] = _xyz(0.46, -0.08, 0.36)  # p1^(2): where the mate is picked
    fixture_insert: list[float] = _xyz(0.68, 0.08, 0.36)  # p2^(2): where the part is picked
    # staging p2^(3): part interface this far before the groove entry
    approach_gap_mm: float = 6.0
    # p2^(4): commanded depth beyond the seat. Arm 1 holds at K0, so arm 2 must push it back
    # f/K0 to load the latch with f: 5.5 mm at the nominal 11 N, 6.9 mm at the strongest part
    # (+25 %), +0.5 mm depth error, -1.0 mm (the latch peaks 1.0 mm before the seat) -> 6.4 mm
    # at least; with a 1.5x margin on the push, 10 mm (assumed). The post-snap push under
    # fixed impedance grows with it, the latch force does not: see fmax_vs_overtravel.png.
    overtravel_mm: float = 10.0
    mate_depth_mm: float = 8.0  # arm 1 tool tip -> groove entry (frame held by its edge), assumed
    # insertion direction of the part (world); None: horizontal, from arm 2 towards arm 1
    insert_axis: list[float] | None = None

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Layout:
        kw = {
            k: (
                list(map(float, v))
                if isinstance(v, list | tuple)
                else None
                if v is None
                else float(v)
            )
            for k, v in d.items()
        }
        return cls(**kw)
