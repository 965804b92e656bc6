"""What a dataset writer may prove it wrote: its staging names and its commit journal.

A writer removes nothing but these (a user's notes or raw recordings under ``data/`` are
never touched); ``validate`` uses them to tell an unfinished write from foreign files.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

# -- what a writer may prove it wrote ---------------------------------------------------
# A writer removes nothing but its own staging names and the files its journal lists:
# a user's notes or raw recordings kept under data/ are never touched.
JOURNAL = ".snapfit-journal.json"
_STAGING = re.compile(r"^\..+\.\d+\.partial$|^\.meta-link\.\d+$|^\.meta-\d{6}(-plain)?$")


def is_staging_name(name: str) -> bool:
    """A hidden temp name this module creates (``temp_sibling``, meta generations)."""
    return bool(_STAGING.match(name))


def journal_files(root: Path) -> set[str]:
    """Data files an unfinished commit renamed into place (listed before the renames)."""
    try:
        files = json.loads((Path(root) / JOURNAL).read_text()).get("files", [])
    except (OSError, ValueError, AttributeError):
        return set()
    return {f for f in files if isinstance(f, str) and f.startswith("data/") and ".." not in f}
