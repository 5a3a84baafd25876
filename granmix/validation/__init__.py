"""granmix.validation: score the model regime by regime (solid-like, Newtonian, Bagnoldian, soft/high-rate).

Imported on first use (PEP 562).
"""

from granmix._lazy import lazy_attributes

_WHERE = {
    "classify_data_regime": "regimes",
    "classify_model_regime": "regimes",
    "score_dataset": "regimes",
    "score_boyer_law": "regimes",
    "score_paired": "regimes",
    "score_all": "regimes",
    "compare_with_table": "literature",
    "validate_results": "scoring",
    "RegimeScores": "regimes",
    "reference_in_boyer_frame": "boyer_frame",
    "model_in_boyer_frame": "boyer_frame",
    "score_against_boyer_law": "boyer_frame",
}
__all__ = list(_WHERE)


__getattr__ = lazy_attributes(__name__, _WHERE, globals())
