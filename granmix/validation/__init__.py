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
    "validate_results": "results",
    "RegimeScores": "regimes",
}
__all__ = list(_WHERE)


__getattr__ = lazy_attributes(__name__, _WHERE, globals())
