"""Leave-one-subject-out validation of the refit set, and body checks of the planned cycle.

`units` holds what each measured data set says (`DATASETS`), `compare` rebuilds the coefficient
document without each held-out unit and compares, `body` checks the planned cycle's ankles.
``benchmarks/validation.py`` prints the tables.
"""

from .body import (
    BODY_CHECK_HEIGHTS_M,
    BODY_CHECK_SPEEDS_MPS,
    PHYSICAL_PRODUCT_TOLERANCE,
    SHANK_TO_HEIGHT,
    THIGH_TO_HEIGHT,
    body_checks,
    cycle_body_check,
    measured_body_checks,
    physical_checks,
)
from .compare import (
    COVERAGE_TARGET,
    Prediction,
    coverage_table,
    cycle_rmse,
    held_out,
    interval_share,
    leg_length_for,
    model_without,
    predict,
    refused_units,
    summary_table,
    unit_comparisons,
    validation_rows,
)
from .units import DATASETS, Unit, foot_flat_window, loader_patches, units

__all__ = [
    "DATASETS", "Unit", "units", "loader_patches", "foot_flat_window",
    "Prediction", "held_out", "model_without", "leg_length_for", "predict", "unit_comparisons",
    "validation_rows", "refused_units", "summary_table", "cycle_rmse", "coverage_table", "COVERAGE_TARGET",
    "interval_share",
    "BODY_CHECK_SPEEDS_MPS", "BODY_CHECK_HEIGHTS_M", "THIGH_TO_HEIGHT", "SHANK_TO_HEIGHT", "body_checks",
    "cycle_body_check", "measured_body_checks", "physical_checks", "PHYSICAL_PRODUCT_TOLERANCE",
]
