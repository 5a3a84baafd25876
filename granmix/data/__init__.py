"""granmix.data: datasets with provenance, the registry, the digitiser importer and the shipped laws.

The DEM reference runs that make the ``simulated`` datasets are in :mod:`granmix.dem`.

``granmix.data.list()`` and ``granmix.data.load(id)``; ``add_path(folder)`` adds a
user's folder of datasets (or set ``GRANMIX_DATA_PATH``).
"""

from .dataset import (
    KINDS,
    Dataset,
    DatasetError,
    EmptyDatasetError,
    read_dataset,
    validate_dataset_folder,
    write_dataset,
)
from .registry import add_path, list_datasets, load, search_path

list = list_datasets  # noqa: A001  (the documented name: granmix.data.list())

__all__ = [
    "list",
    "load",
    "add_path",
    "search_path",
    "Dataset",
    "DatasetError",
    "EmptyDatasetError",
    "KINDS",
    "read_dataset",
    "validate_dataset_folder",
    "write_dataset",
]
