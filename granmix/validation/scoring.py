"""Validation's entry point: score a calibration's results regime by regime and keep the scores.

``validate_results`` is what ``granmix validate RESULTS`` and the report call. It takes the
loaded results (``granmix.fitting.load_results``: validation sits beside fitting, so it receives
them rather than reading the folder itself) and, given the results folder, writes
``scores.csv`` and ``scored_points.csv`` into it, each through a temporary file and a rename, so
a run killed while writing leaves the old file or the new one.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from granmix import products
from granmix._atomic import write_into_own_folder

from .regimes import RegimeScores, score_all

if TYPE_CHECKING:
    pass

__all__ = ["validate_results"]


def validate_results(results: Any, folder: str | Path | None = None) -> RegimeScores:
    """Score a calibration by regime (solid-like, Newtonian, Bagnoldian, soft/high-rate).

    Parameters
    ----------
    results : granmix.fitting.CalibrationResults
        The loaded results of ``granmix calibrate`` or ``granmix run``.
    folder : str or Path, optional
        The results folder: ``scores.csv`` and ``scored_points.csv`` are written (atomically)
        into it. ``None`` writes nothing.

    Returns
    -------
    RegimeScores
        ``(scores, points, boyer_points, materials)``.
    """
    if folder is not None:  # checked before any work: the scores go only into granmix's own results folder
        from granmix._atomic import marker_of

        mark = marker_of(Path(folder))
        if mark is None or mark.get("kind") not in (None, "calibration results"):
            from granmix._atomic import OutputExistsError

            raise OutputExistsError(
                f"{folder}: not a results folder granmix wrote (no marker of its calibration results); the scores "
                "are not written into a folder granmix did not write"
            )
    scored = score_all(results)
    if folder is not None:
        write_into_own_folder(
            Path(folder),
            "calibration results",
            {
                products.SCORES.name: scored.scores.to_csv(index=False),
                products.SCORED_POINTS.name: scored.points.to_csv(index=False),
            },
        )
    return scored
