"""granmix.validation: score the model regime by regime (solid-like, Newtonian, Bagnoldian, soft/high-rate)."""

from .regimes import classify_data_regime, classify_model_regime, score_dataset, score_boyer_law, score_all

__all__ = ["classify_data_regime", "classify_model_regime", "score_dataset", "score_boyer_law", "score_all"]
