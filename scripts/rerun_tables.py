"""The re-run of the dry campaign against the original, for docs/dem.md (from the shipped ``granmix-dem-dry-v6``).

``python scripts/rerun_tables.py [--docs docs/dem.md]``: prints the block, or with ``--docs`` writes
it between the ``dry-rerun`` markers of that file.
"""

from __future__ import annotations

import sys
from pathlib import Path

import granmix.data as gd


def rerun_text() -> str:
    """Medians of the new-over-old standard errors, the RMS shift, and how many states are in."""
    if "granmix-dem-dry-v6" not in {r["id"] for r in gd.list_datasets()}:
        return "No point of the re-run has finished yet."
    ds = gd.load("granmix-dem-dry-v6")
    c = ds.metadata["provenance"]["rerun_comparison"]
    pending = len(ds.metadata["provenance"].get("pending_points") or [])
    med, rms = c["median_sem_ratio"], c["rms_shift_z"]
    return (
        f"`granmix-dem-dry-v6` ({ds.n_points} of {ds.n_points + pending} states re-run so far; the default "
        "calibration still fits `granmix-dem-dry`): over the "
        f"{c['n_steady_in_both']} states steady in both runs, the current rule's standard error over the old "
        f"one has median {med['tau_star']:.2f} for `tau*` and {med['p_star']:.2f} for `p*`; the two runs of a "
        f"state (independent trajectories) differ by an RMS of {rms['tau_star']:.2f} and {rms['p_star']:.2f} "
        "combined standard errors (about 1 with honest errors; the old errors in the combination are too small)."
    )


def main() -> None:
    if "--docs" in sys.argv:
        doc = Path(sys.argv[sys.argv.index("--docs") + 1])
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from doc_blocks import replace_block

        replace_block(doc, "dry-rerun", "\n" + rerun_text() + "\n")
    else:
        print(rerun_text())


if __name__ == "__main__":
    main()
