"""The snapfit/1 dataset: schema, Parquet store, validation (synthesis and ingest live here too)."""

from snapfit.dataset.reader import Dataset, open_dataset
from snapfit.dataset.schema import (
    FORMAT_VERSION,
    MODALITIES,
    SAMPLE_RATE_HZ,
    Channel,
    Trial,
    TrialMeta,
    standard_channels,
)
from snapfit.dataset.store import DatasetWriter, write_dataset
from snapfit.dataset.validate import validate

__all__ = [
    "FORMAT_VERSION",
    "MODALITIES",
    "SAMPLE_RATE_HZ",
    "Channel",
    "Dataset",
    "DatasetWriter",
    "Trial",
    "TrialMeta",
    "open_dataset",
    "standard_channels",
    "validate",
    "write_dataset",
]
