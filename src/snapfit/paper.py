"""The paper's published numbers (``snapfit/data/paper_tables.yaml``), for every table maker."""

from __future__ import annotations

from functools import cache
from importlib import resources
from typing import Any

import yaml


@cache
def paper_tables() -> dict[str, Any]:
    text = resources.files("snapfit").joinpath("data/paper_tables.yaml").read_text()
    return yaml.safe_load(text)
