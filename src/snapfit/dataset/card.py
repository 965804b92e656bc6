"""The dataset card: ``README.md`` with Hugging Face YAML front matter, made from info.json.

The writer puts it in the metadata directory (``meta/README.md``, written before
``info.json`` and switched in with the rest of the metadata by the one ``meta`` rename),
and the dataset root's ``README.md`` is a symlink to it: the card always describes the
committed generation, and a crashed write leaves none that a reader could take for it.
``datasets.load_dataset(DIR)`` reads its ``configs`` (the data files) and
``dataset_info.features`` (one column per channel, typed as in the Parquet files).
``snapfit publish`` puts a regular-file copy, with the name, license and description
given to it, at the archive's root.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import yaml

from snapfit.dataset.atomic import fsync_dir

CARD = "README.md"
DEFAULT_LICENSE = "cc-by-4.0"  # as snapfit publish's default (conf/publish.yaml)
GENERATOR = "snapfit"  # the card's `generator:` key: a root README.md that snapfit may replace
PAPER_ARXIV = "2511.18153"
CITATION = """@misc{kumar2025snapfit,
  title         = {A Coordinated Dual-Arm Framework for Delicate Snap-Fit Assemblies},
  author        = {Kumar, Shreyas and S, Barat and Das, Debojit and Desai, Yug and Jain, Siddhi
                   and Kumar, Rajesh and Palanthandalam-Madapusi, Harish J.},
  year          = {2025},
  eprint        = {2511.18153},
  archivePrefix = {arXiv}
}"""


def features(info: dict[str, Any]) -> list[dict[str, str]]:
    """The data files' columns as ``datasets`` features (store.trial_table's schema)."""
    cols = [{"name": "trial_id", "dtype": "int64"}, {"name": "t", "dtype": "float64"}]
    return cols + [{"name": c["name"], "dtype": "float32"} for c in info["channels"]]


def front_matter(info: dict[str, Any], name: str, license: str) -> dict[str, Any]:
    return {
        "license": license.lower(),
        "pretty_name": name,
        "generator": GENERATOR,
        "tags": ["robotics", "snap-fit", "time-series", f"arxiv:{PAPER_ARXIV}"],
        "configs": [{"config_name": "default", "data_files": "data/*/*.parquet"}],
        "dataset_info": {"config_name": "default", "features": features(info)},
    }


def card_text(
    info: dict[str, Any],
    name: str = "snapfit dataset",
    license: str = DEFAULT_LICENSE,
    description: str = "",
) -> str:
    """The whole README.md for a dataset's info.json (deterministic: no dates, no paths)."""
    counts = info["counts"]
    head = yaml.safe_dump(front_matter(info, name, license), sort_keys=False, width=100)
    rows = "\n".join(
        f"| `{c['name']}` | {c['modality']} | {c['unit']} | {c['sensor']} | {c['mounting']} | "
        f"{'yes' if c.get('nullable') else 'no'} |"
        for c in info["channels"]
    )
    outcomes = ", ".join(f"{k} {v}" for k, v in counts.get("by_outcome", {}).items())
    parts = ", ".join(f"{k} {v}" for k, v in counts.get("by_part", {}).items())
    body = f"""# {name}

{description.strip() or "Multimodal snap-fit insertion trials in the snapfit/1 format."}

- format: `{info["format"]}`, {info["sample_rate_hz"]:g} Hz, generation {info["generation"]}
- {counts["trials"]} trials, {counts["samples"]} samples in {counts["files"]} data file(s)
- robots: {", ".join(info.get("robots", []))}; parts: {parts}
- outcomes: {outcomes}

Each row of `data/chunk-XXX/file-XXX.parquet` is one sample: `trial_id`, `t` (s since the
trial's first sample), one float32 column per channel (null: a sensor the robot lacks).
`meta/trials.parquet` holds one row per trial (part, robot, outcome, snap onsets, split);
`meta/info.json` the channel table and the sha256 of every file. Read it with
`snapfit.loaders.open(DIR)` or `datasets.load_dataset(DIR)`.

## Channels

| channel | modality | unit | sensor | mounting | nullable |
| --- | --- | --- | --- | --- | --- |
{rows}

## Citation

The sensor suite and protocol follow Kumar et al. (arXiv {PAPER_ARXIV}):

```bibtex
{CITATION}
```
"""
    return f"---\n{head}---\n\n{body}"


def link_root_card(root: Path) -> None:
    """Make ``root/README.md`` the symlink to ``meta/README.md`` unless a README.md of the
    user's is there (a regular file snapfit did not generate is never replaced)."""
    card = root / CARD
    if card.is_symlink():
        return
    if card.exists() and not _generated(card):
        return
    tmp = root / f".{CARD}.link.{os.getpid()}"
    if tmp.is_symlink() or tmp.exists():
        tmp.unlink()
    os.symlink(f"meta/{CARD}", tmp)
    os.replace(tmp, card)
    fsync_dir(root)


def _generated(path: Path) -> bool:
    """A card snapfit wrote (e.g. the regular-file copy an archive from publish holds)."""
    try:
        head = path.read_text()[:4000]
    except (OSError, UnicodeDecodeError):
        return False
    return head.startswith("---\n") and f"\ngenerator: {GENERATOR}\n" in head
