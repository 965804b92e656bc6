"""Reading snapfit/1 datasets: list and filter trials, read one trial cheaply."""

from __future__ import annotations

from collections import OrderedDict
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from snapfit.dataset.atomic import sha256_file
from snapfit.dataset.layout import INFO_JSON
from snapfit.dataset.layout import info_path as layout_info_path
from snapfit.dataset.lock import reader_lock
from snapfit.dataset.schema import (
    Channel,
    TrialMeta,
    channels_from_table,
    channels_of,
)
from snapfit.dataset.validate import read_info
from snapfit.errors import SnapfitError


def _first_line(e: BaseException) -> str:
    lines = str(e).strip().splitlines()
    return lines[0] if lines else e.__class__.__name__


class Dataset:
    """An opened dataset directory. Only ``meta/`` is read on open."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        info_path = layout_info_path(self.path)
        if not info_path.is_file():
            raise SnapfitError(f"not a snapfit dataset (no {INFO_JSON})", self.path)
        # info.json and trials.parquet are read together under the shared lock, so a
        # concurrent append can never pair one generation's info with another's trials.
        with reader_lock(self.path):
            self.info: dict[str, Any] = read_info(self.path)
            self._trials = self._read_trials()
            self.info_sha256 = sha256_file(info_path)  # the same generation as self.info
        self.channels: list[Channel] = channels_from_table(self.info["channels"])
        self.sample_rate_hz = float(self.info["sample_rate_hz"])
        # Open files keep their footer (~1 MB for hundreds of row groups) in memory:
        # an LRU bounded by ``max_open_files`` keeps a long scan's memory flat.
        self.max_open_files = 4
        self._files: OrderedDict[str, pq.ParquetFile] = OrderedDict()
        self._starts: dict[str, np.ndarray] = {}

    def __repr__(self) -> str:
        c = self.info["counts"]
        return f"Dataset({str(self.path)!r}, trials={c['trials']}, samples={c['samples']})"

    def __len__(self) -> int:
        return int(self.info["counts"]["trials"])

    def fingerprint(self) -> dict[str, Any]:
        """What identifies this dataset wherever it lies (a checkpoint records it instead
        of a path): its directory name, the sha256 of its meta/info.json (which holds
        every data file's sha256) and its trial count."""
        return {
            "name": self.path.resolve().name,
            "info_sha256": self.info_sha256,
            "trials": len(self),
        }

    def _read_trials(self) -> pa.Table:
        path = self.path / "meta" / "trials.parquet"
        try:
            return pq.read_table(path)
        except (OSError, pa.ArrowException) as e:
            raise SnapfitError(f"not a readable Parquet file ({_first_line(e)})", path) from None

    @cached_property
    def trials(self) -> pd.DataFrame:
        """The trial table, indexed by trial_id."""
        df = self._trials.to_pandas()
        df = df.set_index("trial_id", drop=False)
        df.index.name = None  # keep `trial_id` unambiguous as a column (sort_values, merges)
        return df

    @property
    def channel_names(self) -> list[str]:
        return [c.name for c in self.channels]

    def modality_channels(self, modality: str) -> list[str]:
        return channels_of(self.channels, modality)

    def select(self, **filters: Any) -> pd.DataFrame:
        """Trials whose columns match, e.g. ``select(robot="fr3", part=["usb_c"], split="test")``.

        A value may be a scalar or a list of accepted values.
        """
        df = self.trials
        for key, want in filters.items():
            if want is None:
                continue
            if key not in df.columns:
                raise SnapfitError(f"cannot filter by {key!r}; trial columns: {list(df.columns)}")
            values = list(want) if isinstance(want, list | tuple | set) else [want]
            df = df[df[key].isin(values)]
        return df

    def meta(self, trial_id: int) -> TrialMeta:
        return TrialMeta.from_row(self._row(trial_id))

    def _row(self, trial_id: int) -> dict[str, Any]:
        try:
            return self.trials.loc[int(trial_id)].to_dict()
        except KeyError:
            raise SnapfitError(f"no trial {trial_id}", self.path) from None

    def _parquet(self, rel: str) -> pq.ParquetFile:
        if rel in self._files:
            self._files.move_to_end(rel)
        else:
            try:
                self._files[rel] = pq.ParquetFile(self.path / rel)
            except (OSError, pa.ArrowException) as e:
                raise SnapfitError(
                    f"not a readable Parquet file ({_first_line(e)}); run snapfit validate",
                    self.path / rel,
                ) from None
            while len(self._files) > self.max_open_files:
                self._files.popitem(last=False)
        return self._files[rel]

    def _resolve_columns(self, channels: list[str] | str | None) -> list[str]:
        if channels is None:
            return self.channel_names
        if isinstance(channels, str):
            return self.modality_channels(channels)
        unknown = [c for c in channels if c not in self.channel_names]
        if unknown:
            raise SnapfitError(f"unknown channels {unknown}", self.path)
        return list(channels)

    def read_table(self, trial_id: int, channels: list[str] | str | None = None) -> pa.Table:
        """One trial as Arrow, reading only its row group(s) and the asked columns.

        ``channels``: None (all), a modality name, or a list of channel names.
        """
        row = self._row(trial_id)
        cols = ["t", *self._resolve_columns(channels)]
        pf = self._parquet(row["file"])
        starts = self._group_starts(row["file"])
        first = int(np.searchsorted(starts, row["row_start"], side="right")) - 1
        last = int(np.searchsorted(starts, row["row_stop"], side="left"))
        try:
            table = pf.read_row_groups(list(range(first, last)), columns=cols)
        except (OSError, pa.ArrowException) as e:
            raise SnapfitError(
                f"unreadable Parquet data ({_first_line(e)}); run snapfit validate",
                self.path / row["file"],
            ) from None
        return table.slice(row["row_start"] - int(starts[first]), row["n_samples"])

    def _group_starts(self, rel: str) -> np.ndarray:
        """First row of each row group of a data file (cached)."""
        if rel not in self._starts:
            meta = self._parquet(rel).metadata
            sizes = [meta.row_group(g).num_rows for g in range(meta.num_row_groups)]
            self._starts[rel] = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        return self._starts[rel]

    def read_trial(self, trial_id: int, channels: list[str] | str | None = None) -> pd.DataFrame:
        """One trial as a DataFrame (``t`` + channels; nulls become NaN)."""
        return self.read_table(trial_id, channels).to_pandas()

    def read_arrays(
        self, trial_id: int, channels: list[str] | str | None = None
    ) -> tuple[np.ndarray, np.ndarray, list[str]]:
        """(t[n], X[n, C] float32, channel names) for one trial."""
        table = self.read_table(trial_id, channels)
        names = table.column_names[1:]
        t = table.column("t").to_numpy()
        x = np.empty((table.num_rows, len(names)), np.float32)
        for k, name in enumerate(names):
            x[:, k] = table.column(name).to_numpy(zero_copy_only=False)
        return t, x, names


def open_dataset(path: str | Path) -> Dataset:
    return Dataset(path)
