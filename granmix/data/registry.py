"""Registry of datasets: the shipped ones plus any user folders.

Search path, in order: folders added with :func:`add_path`, the folders in the
environment variable ``GRANMIX_DATA_PATH`` (separated by ``os.pathsep``), and
the datasets shipped inside the package.  A folder on the path holds dataset
folders (``<id>/metadata.json`` + ``<id>/data.csv``); a user's dataset behaves
exactly like a shipped one.  The first folder that has an id wins.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

from granmix._errors import GranmixError

from .dataset import Dataset, DatasetError, read_dataset

__all__ = ["SHIPPED", "add_path", "search_path", "list_datasets", "load", "find", "expand_ids"]

SHIPPED = Path(__file__).parent / "datasets"
_extra_paths: list[Path] = []
#: shipped ids a user's dataset has replaced, warned about once
_WARNED: set = set()
_log = logging.getLogger(__name__)


class UnknownDatasetError(GranmixError, KeyError):
    """No dataset of that id on the search path (a ``KeyError`` too, as before)."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


def add_path(path: str | Path) -> None:
    """Add a folder of datasets (searched before the shipped ones)."""
    p = Path(path)
    if not p.is_dir():
        raise FileNotFoundError(f"{p}: not a folder of datasets")
    if p not in _extra_paths:
        _extra_paths.insert(0, p)


def search_path() -> list[Path]:
    """Folders searched for datasets, first match wins: added folders, ``GRANMIX_DATA_PATH``, the shipped ones."""
    env = [Path(p) for p in os.environ.get("GRANMIX_DATA_PATH", "").split(os.pathsep) if p]
    return [*_extra_paths, *env, SHIPPED]


def _candidates():
    seen = set()
    for root in search_path():
        if not root.is_dir():
            continue
        for d in sorted(root.iterdir()):
            if d.is_dir() and not d.name.startswith(".") and (d / "metadata.json").exists() and d.name not in seen:
                seen.add(d.name)
                yield d


def find(dataset_id: str) -> Path:
    """The folder of dataset ``dataset_id`` on the search path.

    An unknown id raises :class:`UnknownDatasetError`, with the closest known ids (if any are close)
    and the number known: the whole list, over a hundred ids, would not make a readable one-line error.
    """
    for d in _candidates():
        if d.name == dataset_id:
            shipped = SHIPPED / dataset_id
            if d.parent.resolve() != SHIPPED.resolve() and shipped.is_dir() and dataset_id not in _WARNED:
                _WARNED.add(dataset_id)  # said once per process: the user's own data replace a shipped dataset
                _log.warning(f"dataset {dataset_id!r} is read from {d}, not the shipped one of that id")
            return d
    import difflib

    known = [d.name for d in _candidates()]
    close = difflib.get_close_matches(dataset_id, known, n=3, cutoff=0.6)
    hint = f"did you mean {', '.join(close)}? " if close else ""
    raise UnknownDatasetError(
        f"unknown dataset {dataset_id!r}; {hint}{len(known)} are known ('granmix data list' shows them)"
    )


def expand_ids(patterns: list[str]) -> list[str]:
    """Dataset ids with shell-style patterns expanded (``granmix-dem-viscous-ns2015-*``), in order, once each.

    A plain id is kept as written (an unknown one fails where it is loaded, with the known ids);
    a pattern that matches no dataset on the search path raises :class:`UnknownDatasetError`.
    """
    import fnmatch

    known = None
    out: list[str] = []
    for pat in patterns:
        if not any(c in pat for c in "*?["):
            hits = [pat]
        else:
            known = known if known is not None else [d.name for d in _candidates()]
            hits = sorted(fnmatch.filter(known, pat))
            if not hits:
                raise UnknownDatasetError(f"dataset pattern {pat!r} matches no dataset on the search path")
        out += [h for h in hits if h not in out]
    return out


def load(dataset_id: str) -> Dataset:
    """Load the dataset ``dataset_id`` (``KeyError`` if unknown, ``DatasetError`` if malformed)."""
    return read_dataset(find(dataset_id))


def list_datasets() -> list[dict]:
    """One summary record per dataset on the search path (``id``, ``kind``, ``citation``, ``n_points``, ...)."""
    out = []
    for d in _candidates():
        try:
            out.append(read_dataset(d).summary())
        except (DatasetError, ValueError, TypeError, AttributeError, KeyError) as exc:  # one bad folder is listed
            out.append(
                {
                    "id": d.name,
                    "kind": "invalid",
                    "citation": "",
                    "n_points": 0,
                    "empty": True,
                    "error": str(exc),
                    "path": str(d),
                }
            )
    return out
