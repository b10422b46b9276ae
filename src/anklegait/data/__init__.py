"""Gait data: the trial/dataset model, importers for real recordings, the synthetic cohort."""

from anklegait.data.dataset import Dataset, read_dataset, write_dataset
from anklegait.data.schema import (
    IMU_COLUMNS,
    LABEL_COLUMNS,
    META_COLUMNS,
    REQUIRED_COLUMNS,
    DataFormatError,
    validate_frame,
)

__all__ = [
    "IMU_COLUMNS",
    "LABEL_COLUMNS",
    "META_COLUMNS",
    "REQUIRED_COLUMNS",
    "DataFormatError",
    "Dataset",
    "read_dataset",
    "validate_frame",
    "write_dataset",
]
