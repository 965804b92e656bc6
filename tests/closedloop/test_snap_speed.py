"""How fast the lens snaps through in the closed loop (issue 19), and why.

Measured at this code (trial 0 of seed 0, fixed impedance; ``tests/sim/test_pad.py``'s fast
DS lookahead): latch drop (label onset to end of drop) 7 ms on the derived pads with the
lens's back face (sim/backface.py); with the linear 0.9 mm drop before it, 102 ms on the
derived pads, 28 ms on pads 4x thicker (softer than that drop's negative stiffness), 158 ms
rigid; before the dry friction (the law's smoothed Coulomb term taken as a damper) 132 / 82 /
158 ms.
"""

from __future__ import annotations

from typing import Any

import pytest
from hydra import compose, initialize_config_module

from snapfit.closedloop.config import trial_cfg
from snapfit.closedloop.trial import run_trial
from snapfit.sim import bimanual
from snapfit.sim.latches import make_law

FAST = ["ds.lookahead_s=0.05", "episode.settle_s=0.5", "controller=impedance"]


def _trial(*overrides: str) -> dict[str, Any]:
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose("closedloop", overrides=[*FAST, *overrides])
    return run_trial(trial_cfg(cfg), 0).metrics


def test_dry_friction_slides_at_its_limit_while_the_lens_creeps(monkeypatch) -> None:
    """At the DS's sub-mm/s creep the Coulomb friction is its full limit (MuJoCo's dry
    friction, sim/pad.py), not the ~20 mN that tanh(v / 4 mm/s) gave, nor the ~5 mN of the
    solver's default soft friction; and the drop is shorter than that damper allowed."""
    seen: list[tuple[float, float, float, int]] = []

    def recording_law(part, **kw):
        law = make_law(part, **kw)
        step = law.step

        def logged(x, v, *a, **k):
            out = step(x, v, *a, **k)
            seen.append((v, law.coulomb_N, law.dry_N, len(law.onsets)))
            return out

        law.step = logged
        return law

    monkeypatch.setattr(bimanual, "make_law", recording_law)
    m = _trial()
    assert m["outcome"] == "success"
    creep = [(c, d) for v, c, d, n in seen if n == 0 and c > 0.5 and 3e-5 < v < 1e-3]
    assert len(creep) > 100  # the push does creep onto the latch's crest
    # (a few transient steps, 3 of ~900, read 0.7-0.9 of the limit)
    at_limit = [d == pytest.approx(c, rel=0.02) for c, d in creep]
    assert sum(at_limit) >= 0.99 * len(creep)
    assert min(d / c for c, d in creep) > 0.5
    drop_ms = (m["snap_s"] - m["onset_label_s"]) * 1e3
    # 132 ms with the smoothed friction's damper, 102 ms with the dry friction and the linear
    # drop, 7 ms with the back face
    assert drop_ms < 120.0
