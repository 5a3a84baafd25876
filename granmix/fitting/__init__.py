"""granmix.fitting: identify a0 and C_eta (lmfit least squares, emcee posteriors, the paper's eq (40)).

The names below are imported on first use (PEP 562), so that the command line's ``--help`` and
subcommands that do not fit start without loading lmfit, scipy and emcee.
"""

from granmix._lazy import lazy_attributes

_WHERE = {
    "calibrate": "calibration",
    "DEFAULT_CONFIG": "config",
    "load_config": "config",
    "problem_from_config": "config",
    "parameter_specs": "config",
    "fit_least_squares": "least_squares",
    "eq40_calibration": "paper_method",
    "credibility_table": "posterior",
    "identifiability_table": "posterior",
    "pointwise_log_likelihood": "arviz_export",
    "posterior_predictive_table": "posterior",
    "sample_posterior": "sampler",
    "to_inference_data": "arviz_export",
    "prior_sensitivity": "sampler",
    "nu_c_sensitivity": "sensitivity",
    "exact_marginal": "sensitivity",
    "exact_marginal_table": "sensitivity",
    "loo_comparison": "sensitivity",
    "CalibrationProblem": "problem",
    "ConfigError": "problem",
    "DatasetTerm": "problem",
    "ParameterSpec": "problem",
    "load_results": "results",
    "write_results": "results",
}
__all__ = list(_WHERE)


__getattr__ = lazy_attributes(__name__, _WHERE, globals())


def __dir__():
    return sorted(list(globals()) + __all__)
