"""Least-squares polynomial fits with the statistics a reader needs to judge them.

Coefficients are in ascending powers (``c0 + c1 x + c2 x^2 + ...``), the order the coefficient
JSON stores them in. `polynomial`: the fits and their point-level statistics; `uncertainty`:
prediction intervals that count subjects; `selection`: degree and pooling by cross-validation.
"""

from .polynomial import (
    PolynomialFit,
    SelectedFit,
    fit_line_or_quadratic,
    fit_polynomial,
    quadratic_term_p_value,
    t_quantile,
)
from .selection import (
    CANDIDATE_FORMS,
    OFFSET_ALPHA,
    CrossValidatedFit,
    OffsetTest,
    PopulationFit,
    fit_by_cross_validation,
    fit_pooled_or_population_term,
    leave_one_unit_out_rmse,
    population_offset_test,
)
from .uncertainty import (
    MIN_CONDITIONAL_SD_SHARE,
    PREDICTION_LEVEL,
    PredictionInterval,
    cluster_covariance,
    design_matrix,
    person_sd_at_speed,
    pooled_person_sd,
    prediction_interval,
    unit_covariance,
)

__all__ = [
    "t_quantile", "PolynomialFit", "fit_polynomial", "quadratic_term_p_value", "SelectedFit", "fit_line_or_quadratic",
    "PREDICTION_LEVEL", "PredictionInterval", "design_matrix", "cluster_covariance", "unit_covariance",
    "prediction_interval", "leave_one_unit_out_rmse", "CrossValidatedFit", "fit_by_cross_validation",
    "CANDIDATE_FORMS", "PopulationFit", "fit_pooled_or_population_term", "OFFSET_ALPHA", "OffsetTest",
    "population_offset_test", "MIN_CONDITIONAL_SD_SHARE", "person_sd_at_speed", "pooled_person_sd",
]
