"""The README screenshot path: rerun's own viewer, headless, renders a written .rrd to PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from snapfit.app import check_overrides
from snapfit.errors import SnapfitError
from snapfit.viz.app import main
from snapfit.viz.screenshot import render


@pytest.mark.slow
def test_headless_viewer_renders_the_trial(tiny_dataset: Path, tmp_path: Path) -> None:
    rrd = tmp_path / "t.rrd"
    main(check_overrides("viz", [f"dataset={tiny_dataset}", "trial=1", f"out={rrd}"]))
    try:
        png = render(rrd, tmp_path / "t.png", at_s=0.5, size="800x500", settle_s=2.0)
    except SnapfitError as e:
        if "graphics adapter" in str(e):
            pytest.skip(f"no graphics adapter here: {e}")
        raise
    img = np.asarray(Image.open(png).convert("L"), dtype=float)
    assert img.shape[1] >= 800 and img.shape[0] >= 500  # logical points x pixels-per-point
    # a real render, not a blank frame: plots, text and lines give many grey levels
    assert len(np.unique(img)) > 50 and img.std() > 5
    assert not list(tmp_path.glob(".*partial*"))
