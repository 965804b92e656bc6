"""Read a written .rrd back with rerun's own reader (``rerun.chunk.RrdReader``), for tests."""

from __future__ import annotations

import warnings
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rerun.chunk import RrdReader


@dataclass
class Entity:
    """Everything one entity path holds in one recording: temporal rows and static values."""

    times_ns: list[int] = field(default_factory=list)
    columns: dict[str, list[Any]] = field(default_factory=lambda: defaultdict(list))
    static: dict[str, Any] = field(default_factory=dict)

    @property
    def rows(self) -> int:
        return len(self.times_ns)

    def times_s(self) -> np.ndarray:
        return np.asarray(self.times_ns, np.int64) / 1e9


def recordings(path: str | Path) -> dict[str, dict[str, Entity]]:
    """recording_id -> entity path -> Entity, for every recording store in the file."""
    with warnings.catch_warnings():
        # files saved by a streaming server have no footer: rerun warns, then scans the file
        warnings.simplefilter("ignore")
        reader = RrdReader(path)
    out: dict[str, dict[str, Entity]] = {}
    for store in reader.recordings():
        ents: dict[str, Entity] = defaultdict(Entity)
        for chunk in reader.stream(store=store):
            batch = chunk.to_record_batch()
            ent = ents[chunk.entity_path]
            names = [n for n in batch.schema.names if ":" in n]  # Archetype:component
            if chunk.is_static:
                for n in names:
                    ent.static[n] = batch.column(n)[0].as_py()
                continue
            assert "time" in batch.schema.names, chunk.entity_path
            ent.times_ns += batch.column("time").cast("int64").to_pylist()
            for n in names:
                ent.columns[n] += batch.column(n).to_pylist()
        for ent in ents.values():  # chunks may arrive in any order: sort rows by time
            order = np.argsort(ent.times_ns, kind="stable")
            ent.times_ns = [ent.times_ns[i] for i in order]
            for n, col in ent.columns.items():
                ent.columns[n] = [col[i] for i in order]
        out[store.recording_id] = dict(ents)
    return out


def blueprint_count(path: str | Path) -> int:
    return len(RrdReader(path).blueprints())


def marker_peak_ns(ent: Entity) -> int:
    """Time of a vertical marker's peak row (the marked time itself); checks its shape."""
    values = np.ravel(ent.columns["Scalars:scalars"])
    assert ent.rows == 3 and values[1] > values[0] == values[2], values
    return ent.times_ns[1]
