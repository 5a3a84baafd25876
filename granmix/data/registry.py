"""Registry of datasets: the shipped ones plus any user folders.

Search path, in order: folders added with :func:`add_path`, the folders in the
environment variable ``GRANMIX_DATA_PATH`` (separated by ``os.pathsep``), and
the datasets shipped inside the package.  A folder on the path holds dataset
folders (``<id>/metadata.json`` + ``<id>/data.csv``); a user's dataset behaves
exactly like a shipped one.  The first folder that has an id wins.

Two more kinds of id resolve to a dataset:

- ``ID[eta0_star=V]``, the rows at one liquid of a dataset run at several (an ``eta0_star`` column;
  :meth:`granmix.data.dataset.Dataset.rows_at_eta0`);
- an old id that a dataset replaced (``aliases.json`` beside the shipped datasets): it resolves to
  what replaced it, with a ``FutureWarning`` saying so, so a user's config keeps working. The 28
  one-liquid datasets ``granmix-dem-viscous-ns2015-eta*`` are the rows of
  ``granmix-dem-viscous-ns2015`` at their ``eta0*``.
"""

from __future__ import annotations

import json
import logging
import os
import re
import warnings
from functools import lru_cache
from pathlib import Path

from granmix._errors import GranmixError

from .dataset import Dataset, DatasetError, read_dataset

__all__ = ["SHIPPED", "add_path", "search_path", "list_datasets", "load", "find", "expand_ids"]

SHIPPED = Path(__file__).parent / "datasets"
#: ``ID[eta0_star=V]``: the rows of dataset ``ID`` at one liquid
_SELECTOR = re.compile(r"^(?P<base>[^\[\]]+)\[eta0_star=(?P<value>[^\[\]]+)\]$")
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


@lru_cache(maxsize=1)
def aliases() -> dict[str, dict]:
    """Old dataset id -> ``{"id": what replaced it, "why": ...}``, from the shipped ``aliases.json``."""
    from granmix import products

    path = products.DATASET_ALIASES.path(SHIPPED.parent)
    return json.loads(path.read_text())["aliases"] if path.exists() else {}


def resolve(dataset_id: str) -> str:
    """The id ``dataset_id`` stands for: itself, or what replaced it (an old id: ``FutureWarning``)."""
    alias = aliases().get(dataset_id)
    if alias is None:
        return dataset_id
    warnings.warn(
        f"dataset {dataset_id!r} is now {alias['id']!r} ({alias['why']}); the old id will go: use the new one",
        FutureWarning,
        stacklevel=3,
    )
    return alias["id"]


def _selector(dataset_id: str) -> tuple[str, float] | None:
    m = _SELECTOR.match(dataset_id)
    if m is None:
        return None
    try:
        value = float(m.group("value"))
    except ValueError:
        raise UnknownDatasetError(f"dataset {dataset_id!r}: eta0_star={m.group('value')!r} is not a number") from None
    return m.group("base"), value


def find(dataset_id: str) -> Path:
    """The folder of dataset ``dataset_id`` on the search path.

    An unknown id raises :class:`UnknownDatasetError`, with the closest known ids (if any are close)
    and the number known: the whole list, over a hundred ids, would not make a readable one-line error.
    A selector ``ID[eta0_star=V]`` is found in the folder of ``ID``; an old id in what replaced it.
    """
    dataset_id = resolve(dataset_id)
    sel = _selector(dataset_id)
    if sel is not None:
        return find(sel[0])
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

    A plain id (or a selector ``ID[eta0_star=V]``) is kept as written (an unknown one fails where it
    is loaded, with the known ids); a pattern that matches no dataset on the search path raises
    :class:`UnknownDatasetError`. A pattern that matches old ids gives what replaced each, with a
    warning (``granmix-dem-viscous-ns2015-*`` gives ``granmix-dem-viscous-ns2015[eta0_star=V]`` for
    each of the 28 liquids it matched before).
    """
    import fnmatch

    known = None
    out: list[str] = []
    for pat in patterns:
        if not any(c in pat for c in "*?[") or _SELECTOR.match(pat):
            hits = [pat]
        else:
            known = known if known is not None else [d.name for d in _candidates()]
            hits = sorted(fnmatch.filter(known, pat))
            old = sorted(fnmatch.filter(aliases(), pat))
            if old:  # ids a dataset replaced: each gives what replaced it (one liquid's rows)
                bases = dict.fromkeys(_SELECTOR.sub(r"\g<base>", aliases()[o]["id"]) for o in old)
                warnings.warn(
                    f"dataset pattern {pat!r} matches {len(old)} old id(s), now the rows of {', '.join(bases)} "
                    "at their eta0*: name those datasets instead",
                    FutureWarning,
                    stacklevel=2,
                )
                hits += [aliases()[o]["id"] for o in old]
            if not hits:
                raise UnknownDatasetError(f"dataset pattern {pat!r} matches no dataset on the search path")
        out += [h for h in hits if h not in out]
    return out


def load(dataset_id: str) -> Dataset:
    """Load the dataset ``dataset_id`` (``KeyError`` if unknown, ``DatasetError`` if malformed); a selector
    ``ID[eta0_star=V]`` gives the rows of ``ID`` at that liquid, an old id what replaced it.
    """
    dataset_id = resolve(dataset_id)
    sel = _selector(dataset_id)
    if sel is not None:
        return read_dataset(find(sel[0])).rows_at_eta0(sel[1])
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
