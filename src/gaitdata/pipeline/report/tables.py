"""Comparisons of the published rows of Yi et al. 2013's Table 1 with measured data and the refit.

`steps_published_vs_refit` and `joint_rows_table` build the tables of the notebooks
``figures1_2_table1_steps`` and ``table1_joint_rows``. Every derived value (a unit conversion,
a body-size scaling, a value read off a fitted curve) is marked so in the tables. The product
check (slope 1.06) lives in `gaitdata.pipeline.report.slope_check`; its names still import from
here.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ...parameters import EXTREMA_PARAMETERS, STEP_PARAMETERS, scaling_of
from ...scaling import G_MPS2, from_dimensionless, polyval
from ..fitting import PolynomialFit, t_quantile
from ..measured import walking_extrema
from ..models import published
from ..models import walking as refit
from ..models.reference import adult_leg_length_m
from ..sources import oberg1993, oberg1994, schwartz2008, yi2013
from .slope_check import (
    CURVE_SAMPLING_STEP_MPS,
    PAPER_CLAIM,
    PUBLISHED_SLOPE,
    ProductRegression,
    published_step_curves,
    slope_by_speed_range,
    slope_check_datasets,
    slope_check_table,
    speed_product_regression,
)

__all__ = [
    "PUBLISHED_SLOPE", "PAPER_CLAIM", "CURVE_SAMPLING_STEP_MPS", "ProductRegression", "speed_product_regression",
    "slope_by_speed_range",
    "published_step_curves", "slope_check_datasets", "slope_check_table", "refit_step_fits",
    "dimensional_coefficients", "step_params", "STEP_ROW_SPEEDS_MPS", "steps_published_vs_refit",
    "steps_published_vs_group_quadratic",
    "published_fit_to_adult_groups",
    "TABLE1_RANGES", "OBERG1994_VARIABLES", "TIMING_ROWS", "published_walk_parameter", "published_walk_parameters",
    "oberg1993_mean_normal_speed", "schwartz_extrema", "joint_rows_table",
]

# -- Table 1, step rows: published versus refit ---------------------------------------------

def step_params(model, speeds_mps, **options):
    """`gaitdata.GaitModel.params` for the step rows and figures: warns only where a STEP value is extrapolated.

    A speed inside the walking domain may lie outside the data of parameters these tables do not
    show (the arm swing, measured from 0.91 m/s); their warning would say nothing about the
    numbers shown, so it is kept only when a step parameter is among them.
    """
    import warnings

    from ...errors import ExtrapolationWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        params = model.params(speeds_mps, **options)
    shown = {name: lo_hi for name, lo_hi in params.outside_data.items() if name in STEP_PARAMETERS}
    if shown:
        warnings.warn(ExtrapolationWarning(", ".join(f"{name} ({lo:.4g}-{hi:.4g} m/s)" for name, (lo, hi)
                                                     in shown.items()) + ": outside the data of these values"),
                      stacklevel=2)
    return params


def refit_step_fits() -> tuple[dict[str, PolynomialFit], float]:
    """The refit (all 25 groups, dimensionless quadratics) and the reference leg length."""
    leg = adult_leg_length_m()
    return refit.fit_steps(refit.adult_walking_step_groups(leg_length_m=leg)), leg


def dimensional_coefficients(coefficients, kind: str, leg_length_m: float) -> np.ndarray:
    """Coefficients in m/s of a dimensionless polynomial at leg length L (DERIVED, exact).

    ``y_hat = sum c_k v_hat^k`` with ``v_hat = v / sqrt(g L)`` becomes ``y = sum a_k v^k``,
    ``a_k = s * c_k / (g L)^(k/2)`` with ``s = L`` for a length and ``sqrt(g / L)`` for a
    frequency.
    """
    c = np.asarray(coefficients, dtype=float)
    scale = float(from_dimensionless(1.0, kind, leg_length_m))
    return scale * c / np.sqrt(G_MPS2 * leg_length_m) ** np.arange(c.size)


#: Speeds (m/s) of the step-row tables.
STEP_ROW_SPEEDS_MPS = (0.6, 0.8, 1.0, 1.2, 1.39, 1.6, 1.8, 2.0, 2.2, 2.4)


def steps_published_vs_refit(speeds_mps=STEP_ROW_SPEEDS_MPS, level: float = 0.95, *, model=None) -> pd.DataFrame:
    """Table 1 step rows against the refit of the coefficient JSON (what ``gaitdata params`` gives), at fixed speeds.

    One row per parameter and speed at the JSON's reference adult: ``published`` (Table 1, X in
    m/s), ``refit`` (`gaitdata.GaitModel.params`, walking), its 95 % confidence band (the mean
    curve, from the entry's covariance) and prediction interval (a new person,
    `gaitdata.GaitParameters.prediction_intervals`), whether the speed lies in the refit's walking
    domain, and the coefficients of both in m/s (the refit's DERIVED exactly from its
    dimensionless polynomial at the reference leg length).

    Parameters
    ----------
    speeds_mps : sequence of float
    level : float
        Level of the confidence band (the prediction interval is the JSON's, 95 %).
    model : gaitdata.GaitModel, optional
        Default: the packaged coefficient JSON.
    """
    from ... import GaitModel

    model = model if model is not None else GaitModel.load()
    block = model.document["models"]["refit"]["populations"]["adult"]["walk"]
    leg = float(block["reference_leg_length_m"])
    lo, hi = model.speed_domain_mps(population="adult", gait="walk")
    speeds = np.asarray(speeds_mps, dtype=float)
    walk = yi2013.equations()
    walk = walk[(walk["gait"] == "walk") & (walk["column"] == "equation")].set_index("parameter")
    inside = (speeds >= lo - 1e-9) & (speeds <= hi + 1e-9)
    p = step_params(model, np.clip(speeds, lo, hi), population="adult", gait="walk", leg_length_m=leg)
    rows = []
    for name in STEP_PARAMETERS:
        spec = block["parameters"][name]
        kind = scaling_of(name)
        scale = float(from_dimensionless(1.0, kind, leg))
        coefficients = np.asarray(spec["coefficients"], dtype=float)
        x = speeds / np.sqrt(G_MPS2 * leg)
        powers = x[:, None] ** np.arange(coefficients.size)
        se = np.sqrt(np.einsum("ij,jk,ik->i", powers, np.asarray(spec["statistics"]["covariance"]), powers))
        half = t_quantile(level, spec["prediction"]["dof"]) * se * scale
        refit_value = powers @ coefficients * scale
        pi_low, pi_high = (np.asarray(b, dtype=float) for b in p.prediction_intervals[name])
        pub_coefficients = np.asarray(walk.loc[name, "coefficients"], dtype=float)
        refit_mps = dimensional_coefficients(coefficients, kind, leg)
        pub = polyval(pub_coefficients, speeds)
        for i, v in enumerate(speeds):
            rows.append({
                "parameter": name, "speed_mps": v, "published": pub[i], "refit": refit_value[i],
                "refit_ci_low": refit_value[i] - half[i], "refit_ci_high": refit_value[i] + half[i],
                "refit_pi_low": pi_low[i] if inside[i] else float("nan"),
                "refit_pi_high": pi_high[i] if inside[i] else float("nan"),
                "published_minus_refit": pub[i] - refit_value[i],
                "published_in_refit_ci": bool(refit_value[i] - half[i] <= pub[i] <= refit_value[i] + half[i]),
                "in_refit_domain": bool(inside[i]), "refit_domain_low_mps": lo, "refit_domain_high_mps": hi,
                **{f"published_c{k}": c for k, c in enumerate(pub_coefficients)},
                **{f"refit_c{k}_derived": c for k, c in enumerate(refit_mps)},
                "refit_n": int(spec["statistics"]["n"]), "refit_r_squared": float(spec["statistics"]["r_squared"]),
                "refit_degree": coefficients.size - 1, "reference_leg_length_m": leg, "level": level,
            })
    return pd.DataFrame(rows)


def steps_published_vs_group_quadratic(speeds_mps=STEP_ROW_SPEEDS_MPS, level: float = 0.95) -> pd.DataFrame:
    """Table 1 step rows against a quadratic over the adult and children's group means (not the refit).

    A comparison fit: a dimensionless quadratic over every group mean (`refit_step_fits`), the
    data and degree of Table 1's own step rows; the library's refit is `steps_published_vs_refit`.
    One row per parameter and speed: ``published`` (Table 1, X in m/s), ``quadratic`` with its
    confidence band (mean curve) and prediction band (a new group mean), whether the speed lies
    in the group means' domain, and the coefficients of both in m/s (the quadratic's DERIVED
    from the dimensionless fit at the 169 cm reference leg length).
    """
    fits, leg = refit_step_fits()
    root = np.sqrt(G_MPS2 * leg)
    eqs = yi2013.equations()
    walk = eqs[(eqs["gait"] == "walk") & (eqs["column"] == "equation")].set_index("parameter")
    speeds = np.asarray(speeds_mps, dtype=float)
    rows = []
    for name in STEP_PARAMETERS:
        fit = fits[name]
        kind = scaling_of(name)
        scale = float(from_dimensionless(1.0, kind, leg))
        x = speeds / root
        ci = fit.confidence_band(x, level)
        pi = fit.prediction_band(x, level)
        pub_coefficients = np.asarray(walk.loc[name, "coefficients"], dtype=float)
        quadratic_coefficients = dimensional_coefficients(fit.coefficients, kind, leg)
        pub = polyval(pub_coefficients, speeds)
        for i, v in enumerate(speeds):
            rows.append({
                "parameter": name,
                "speed_mps": v,
                "published": pub[i],
                "quadratic": fit(x[i]) * scale,
                "quadratic_ci_low": ci[0][i] * scale,
                "quadratic_ci_high": ci[1][i] * scale,
                "quadratic_pi_low": pi[0][i] * scale,
                "quadratic_pi_high": pi[1][i] * scale,
                "published_minus_quadratic": pub[i] - fit(x[i]) * scale,
                "published_in_quadratic_ci": bool(ci[0][i] * scale <= pub[i] <= ci[1][i] * scale),
                "in_groups_domain": bool(fit.x_min * root - 1e-9 <= v <= fit.x_max * root + 1e-9),
                "groups_domain_low_mps": fit.x_min * root,
                "groups_domain_high_mps": fit.x_max * root,
                **{f"published_c{k}": pub_coefficients[k] for k in range(3)},
                **{f"quadratic_c{k}_derived": quadratic_coefficients[k] for k in range(3)},
                "quadratic_n": fit.n,
                "quadratic_r_squared": fit.r_squared,
                "reference_leg_length_m": leg,
                "level": level,
            })
    return pd.DataFrame(rows)


def published_fit_to_adult_groups() -> pd.DataFrame:
    """How far the published Table 1 step curves sit from the adult group means (residuals)."""
    groups = refit.adult_walking_step_groups()
    adults = groups[groups["population"] == "adult"]
    eqs = yi2013.equations()
    walk = eqs[(eqs["gait"] == "walk") & (eqs["column"] == "equation")].set_index("parameter")
    rows = []
    for name in STEP_PARAMETERS:
        for source, part in adults.groupby("source", sort=True):
            predicted = polyval(walk.loc[name, "coefficients"], part["speed_mps"].to_numpy(float))
            residual = part[name].to_numpy() - predicted
            rows.append({"parameter": name, "source": source, "n_groups": len(part),
                         "mean_residual": float(residual.mean()),
                         "rms_residual": float(np.sqrt(np.mean(residual**2)))})
    return pd.DataFrame(rows)


# -- Table 1, joint rows: published versus Öberg 1994 and Schwartz 2008 -------------------------

#: Published Table 1 range rows: ``hip_range_deg`` is the hip-JOINT range
#: (`gaitdata.pipeline.measured.HIP_JOINT_RANGE`), the knee ranges those of `gaitdata.parameters.RANGES`;
#: every one a column of `gaitdata.pipeline.measured.walking_extrema`.
TABLE1_RANGES = ("hip_range_deg", "knee_stance_range_deg", "knee_swing_range_deg")

#: Öberg 1994 pooled variables compared with each Table 1 range row.
OBERG1994_VARIABLES = {
    "hip_range_deg": "hip_flexion_extension_excursion",
    "knee_stance_range_deg": "knee_flexion_midstance",
    "knee_swing_range_deg": "knee_flexion_peak_swing",
}

TIMING_ROWS = tuple(name for name in EXTREMA_PARAMETERS if name.endswith("_pct"))


def published_walk_parameters() -> dict:
    """Table 1's rows as the published model set gives them: parameter name -> its JSON entry."""
    return published.model_set()["populations"]["adult"]["walk"]["parameters"]


def published_walk_parameter(name: str, speeds_mps, *, parameters: dict | None = None) -> np.ndarray:
    """A Table 1 row (X in m/s after the unit corrections of `gaitdata.published`).

    Parameters
    ----------
    name : str
        Parameter name, e.g. ``"knee_swing_range_deg"``.
    speeds_mps : float or array_like
        Walking speeds, m/s.
    parameters : dict, optional
        `published_walk_parameters` read once by a caller that needs many rows (building the
        published set reads and parses the transcription); default: read here.
    """
    spec = (published_walk_parameters() if parameters is None else parameters)[name]
    return polyval(spec["coefficients"], speeds_mps)


def oberg1993_mean_normal_speed() -> dict[str, float]:
    """Unweighted mean of the Öberg 1993 normal-speed group means, by sex and overall (m/s)."""
    table = oberg1993.normal_speed_groups()
    out = {str(sex): float(part["speed_mps"].mean()) for sex, part in table.groupby("sex")}
    out["all"] = float(table["speed_mps"].mean())
    return out


def schwartz_extrema(curve: str = "hip") -> pd.DataFrame:
    """Extrema of the Schwartz 2008 group MEAN curves with the hip curve of choice named ``hip_*``.

    A view of the one measured table, `gaitdata.pipeline.measured.walking_extrema`, at the 169 cm
    reference adult.

    Parameters
    ----------
    curve : {"hip", "thigh"}
        Which curve the ``hip_*`` columns hold: hip flexion (thigh relative to pelvis, as
        measured) or the thigh angle to the vertical (DERIVED, `schwartz2008.thigh_to_vertical_curves`).
        The knee is always the measured knee flexion.

    Returns
    -------
    pandas.DataFrame
        One row per speed group: ``speed_group``, ``speed_hat`` (the group's mean dimensionless
        speed, as published), ``speed_mps_adult`` (DERIVED: scaled to the 169 cm reference
        adult), ``hip_curve``, the ``<extremum>_deg`` / ``<extremum>_pct`` of
        `gaitdata.parameters.EXTREMA_PARAMETERS` and the ranges `TABLE1_RANGES` and
        ``thigh_range_deg`` (DERIVED from the extrema; ``hip_range_deg`` is the hip joint's whichever
        ``curve``).
    """
    if curve not in ("hip", "thigh"):
        raise ValueError(f"curve {curve!r} must be 'hip' or 'thigh'")
    table = walking_extrema(leg_length_m=adult_leg_length_m())
    hip = [name for name in EXTREMA_PARAMETERS if name.startswith("hip_")]
    if curve == "hip":
        table = table.assign(**{name: table["hipjoint_" + name.removeprefix("hip_")] for name in hip})
    columns = ["speed_group", "speed_hat", "speed_mps_scaled", *EXTREMA_PARAMETERS, *TABLE1_RANGES, "thigh_range_deg"]
    out = table[columns].rename(columns={"speed_mps_scaled": "speed_mps_adult"})
    out.insert(3, "hip_curve", curve)
    return out


def joint_rows_table() -> pd.DataFrame:
    """Table 1 joint rows (ranges and % cycle) against every measured value the package has.

    Long table, one row per Table 1 quantity and comparison point:

    - ``oberg1994``: pooled normal-speed angles by sex and side (measured), placed at the
      Öberg 1993 mean normal speed of that sex (ASSUMPTION: Öberg 1994 gives no speed; the two
      papers report the same cohort);
    - ``schwartz2008_mean_curve``: extrema of the children's group mean curves (measured
      curves, extrema and ranges DERIVED), at the group's dimensionless speed scaled to the
      169 cm adult (DERIVED: assumes dynamic similarity between children and adults);
    - ``schwartz2008_anova``: knee swing range from the ANOVA sheet's means of per-child values
      (max knee flexion in swing - max knee extension; DERIVED difference of measured means);
    - ``schreiber2019``: the adults the walking refit rests on, each subject at each of his
      measured speeds: the knee ranges (DERIVED differences of his extrema) and every timing row
      (the hip is his thigh to the vertical: Table 1's hip-joint range is not compared).

    Columns: ``quantity``, ``unit``, ``source``, ``group``, ``speed_mps``, ``speed_basis``,
    ``measured``, ``published`` (Table 1 at that speed), ``published_minus_measured``,
    ``derived`` (what in the row is derived), ``note``.
    """
    extremes = schwartz_extrema("hip")
    table1 = published_walk_parameters()  # read once for the table's ~200 rows
    speed_basis = _scaled_speed()
    return pd.DataFrame(_oberg1994_rows(table1) + _mean_curve_rows(extremes, table1, speed_basis)
                        + _anova_rows(extremes, table1, speed_basis) + _schreiber_rows(table1))


def _scaled_speed() -> str:
    """How a children's group speed is placed among adults' (the leg length computed, not typed)."""
    return (f"DERIVED: group dimensionless speed x sqrt(g L), L = {adult_leg_length_m():.3f} m "
            f"({published.REFERENCE_HEIGHT_M * 100:g} cm adult)")


def _schreiber_rows(table1: dict) -> list[dict]:
    """Table 1's knee ranges and every timing row against each Schreiber 2019 adult at his own speeds."""
    from ...parameters import RANGES
    from ..measured import subject_extrema

    rows = []
    for row in subject_extrema("schreiber2019").itertuples(index=False):
        v = float(row.speed_mps)
        values = {name: getattr(row, parts.peak) - getattr(row, parts.trough) for name, parts in RANGES.items()
                  if name in TABLE1_RANGES}
        values.update({name: float(getattr(row, name)) for name in TIMING_ROWS})
        for quantity, measured in values.items():
            pub = float(published_walk_parameter(quantity, v, parameters=table1))
            unit = "deg" if quantity.endswith("_deg") else "%cycle"
            difference = pub - measured
            if unit == "%cycle":
                difference = (difference + 50.0) % 100.0 - 50.0
            rows.append({
                "quantity": quantity, "unit": unit, "source": "schreiber2019",
                "group": f"{row.subject} {row.condition}", "speed_mps": v,
                "speed_basis": "measured (the subject's own walking speed)",
                "measured": float(measured), "measured_sd": float("nan"),
                "published": pub, "published_minus_measured": difference,
                "derived": "extrema of the subject's mean curve" + ("; range = difference of extrema"
                                                                    if unit == "deg" else ""),
                "note": "Schreiber & Moissenet 2019 adult (the refit's walkers); knee flexion as measured",
            })
    return rows


def _oberg1994_rows(table1: dict) -> list[dict]:
    """Öberg 1994 pooled normal-speed angles at the Öberg 1993 mean normal speed of each sex."""
    rows = []
    speeds = oberg1993_mean_normal_speed()
    pooled = oberg1994.pooled_angles()
    for quantity, variable in OBERG1994_VARIABLES.items():
        for row in pooled[pooled["variable"] == variable].itertuples(index=False):
            v = speeds[str(row.sex)]
            pub = float(published_walk_parameter(quantity, v, parameters=table1))
            rows.append({
                "quantity": quantity, "unit": "deg", "source": "oberg1994",
                "group": f"{row.sex} {row.side}", "speed_mps": v,
                "speed_basis": f"ASSUMED: Öberg 1993 mean normal speed of sex {row.sex} (unweighted)",
                "measured": float(row.mean_deg), "measured_sd": float(row.sd_deg),
                "published": pub, "published_minus_measured": pub - float(row.mean_deg),
                "derived": "speed assumed",
                "note": f"Öberg 1994 {variable} (pooled 10-79 y)",
            })
    return rows


def _mean_curve_rows(extremes: pd.DataFrame, table1: dict, speed_basis: str) -> list[dict]:
    """Table 1 ranges and timings against the extrema of the Schwartz 2008 group-mean curves."""
    rows = []
    for row in extremes.itertuples(index=False):
        v = row.speed_mps_adult
        for quantity in TABLE1_RANGES + TIMING_ROWS:
            measured = float(getattr(row, quantity))
            pub = float(published_walk_parameter(quantity, v, parameters=table1))
            unit = "deg" if quantity.endswith("_deg") else "%cycle"
            difference = pub - measured
            if unit == "%cycle":  # timing is circular: the nearer way round
                difference = (difference + 50.0) % 100.0 - 50.0
            rows.append({
                "quantity": quantity, "unit": unit, "source": "schwartz2008_mean_curve",
                "group": row.speed_group, "speed_mps": v, "speed_basis": speed_basis,
                "measured": measured, "measured_sd": float("nan"),
                "published": pub, "published_minus_measured": difference,
                "derived": "speed scaled; extrema of the mean curve"
                           + ("; range = difference of extrema" if unit == "deg" else ""),
                "note": "hip = hip flexion (thigh relative to pelvis) as measured; typically developing "
                        "children (ages not in the workbook)",
            })
    return rows


def _anova_rows(extremes: pd.DataFrame, table1: dict, speed_basis: str) -> list[dict]:
    """Table 1's knee swing range against the ANOVA sheet's means of per-child values."""
    anova = schwartz2008.kinematic_parameters().set_index(["quantity", "speed_group"])
    rows = []
    for row in extremes.itertuples(index=False):
        flexion = anova.loc[("knee_flexion_maximum_swing", row.speed_group), "mean"]
        extension = anova.loc[("knee_extension_maximum", row.speed_group), "mean"]
        measured = float(flexion - extension)
        pub = float(published_walk_parameter("knee_swing_range_deg", row.speed_mps_adult, parameters=table1))
        rows.append({
            "quantity": "knee_swing_range_deg", "unit": "deg", "source": "schwartz2008_anova",
            "group": row.speed_group, "speed_mps": row.speed_mps_adult, "speed_basis": speed_basis,
            "measured": measured, "measured_sd": float("nan"),
            "published": pub, "published_minus_measured": pub - measured,
            "derived": "speed scaled; difference of two measured group means",
            "note": "ANOVA sheet: mean Max Knee Flex (swing) - mean Max Knee Ext (per-child values)",
        })
    return rows
