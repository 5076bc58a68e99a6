"""Arm swing from the measured arm: the shoulder follows the opposite leg's thigh, scaled and offset.

Data: the upper arm (acromion to elbow) to the vertical of the arm OPPOSITE the stride leg, per
subject and speed: Schreiber 2019 (9 adults walking, 18 mean curves of 1-2 strides) and Hamner
2013 from the study's original IK (5 adult men running at 2-5 m/s, 20 mean curves of 9-16
strides). Speeds are made dimensionless with each subject's leg length (`gaitdata.pipeline.measured.ADULT_LEG_RULE`).

Form (A), the one exported (`ARM_PARAMETERS`)::

    shoulder(t) = shoulder_offset_deg + shoulder_gain_ratio x thigh(t - shoulder_lag_pct)

with ``thigh`` the thigh-to-vertical angle of the leg opposite the arm (the stride leg of the
arm's curve: the mannequin's left shoulder follows the right hip). The lag is one constant per
gait, fitted to all curves together (`common_lag_pct`: the lag minimising the summed squared
error, each curve with its own offset and gain); offset and gain are then fitted per curve at
that lag (`arm_table`) and as polynomials in dimensionless speed of the degree with the lowest
leave-one-subject-out error (`fit_arm`).

Form (B), compared only (`compare_forms`): the arm's two extrema (angle and % cycle) as
polynomials in dimensionless speed, joined by the training subjects' mean normalised shape (the
planner's template method). Both are scored by leave-one-subject-out RMSE of the whole arm cycle,
with the subject's own thigh and with the other subjects' mean thigh (what a planner supplies).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ...parameters import ARM_PARAMETERS
from ..extrema import arm_extrema, unwrap_extrema
from ..fitting import (
    CrossValidatedFit,
    PolynomialFit,
    fit_by_cross_validation,
    fit_polynomial,
    prediction_interval,
)
from ..measured import ADULT_LEG_RULE, RUNNING_THIN_BASE, WALKING_SUBJECTS_BASE, SubjectCurves, subject_curves
from .specs import parameter_spec

__all__ = [
    "ARM_SOURCES", "LAG_SEARCH_PCT", "arm_curves", "common_lag_pct", "offset_and_gain", "lag_rmses", "arm_table",
    "fit_arm", "arm_cycle", "compare_forms", "arm_parameter_specs", "as_child", "CHILD_ARM_LABEL",
]

#: What a child's arm rests on (there are no children's arm data here).
CHILD_ARM_LABEL = "adult arm swing applied to the child at equal dimensionless speed (no children's arm data)"

#: Gait -> the data set of the measured arm.
ARM_SOURCES = {"walk": "schreiber2019", "run": "hamner2013_ik"}
#: Lags searched (% cycle): a 0.25 % grid, then 0.01 % steps around its best.
LAG_SEARCH_PCT = (-15.0, 15.0)
_LAG_STEPS_PCT = (0.25, 0.01)
#: Degrees tried for offset and gain against dimensionless speed.
ARM_DEGREES = (0, 1)


def _periodic(pct, values, at_pct) -> np.ndarray:
    return np.interp(np.asarray(at_pct, dtype=float) % 100.0, pct, values, period=100.0)


def _open(curve: SubjectCurves) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One period of a curve (closing sample dropped): pct, thigh, arm."""
    return curve.cycle_pct[:-1], curve.thigh_deg[:-1], curve.arm_deg[:-1]


def arm_curves(gait: str, *, exclude_subjects=()) -> list[SubjectCurves]:
    """The measured arm curves of a gait (`ARM_SOURCES`), without ``exclude_subjects``."""
    return [c for c in subject_curves(ARM_SOURCES[gait]) if c.subject not in set(exclude_subjects)]


def offset_and_gain(curve: SubjectCurves, lag_pct: float, *, thigh_deg=None) -> tuple[float, float, float]:
    """Least-squares (offset deg, gain, RMSE deg) of one arm curve on its thigh (or ``thigh_deg``) at a lag."""
    pct, thigh, arm = _open(curve)
    if thigh_deg is not None:
        thigh = np.asarray(thigh_deg, dtype=float)[: pct.size]
    lagged = _periodic(pct, thigh, pct - lag_pct)
    design = np.column_stack([np.ones_like(lagged), lagged])
    (offset, gain), *_ = np.linalg.lstsq(design, arm, rcond=None)
    rmse = float(np.sqrt(np.mean((design @ (offset, gain) - arm) ** 2)))
    return float(offset), float(gain), rmse


def lag_rmses(curve: SubjectCurves, lags: np.ndarray) -> tuple[float, ...]:
    """RMSE (deg) of one arm curve on its thigh at each of ``lags`` (% cycle), each with its own offset and gain."""
    return tuple(offset_and_gain(curve, lag)[2] for lag in lags)


def _best_lag(curves: list[SubjectCurves], *, rmse_memo: dict | None = None) -> float:
    """Grid search of the lag minimising the summed squared error, coarse then fine (`_LAG_STEPS_PCT`).

    ``rmse_memo``: ``{(id(curve), lags): RMSEs}`` shared by the searches of one table (`arm_table`):
    each curve's own search tries the coarse lags of the common one, the same numbers, computed once.
    Each curve's RMSEs over a grid are one call of `lag_rmses`, which the validation's rebuilds
    share across documents (`gaitdata.pipeline.validation.incremental.BY_CONTENT`).
    """
    memo = {} if rmse_memo is None else rmse_memo

    def rmses(curve, lags):
        key = (id(curve), lags.tobytes())
        if key not in memo:
            memo[key] = lag_rmses(curve, lags)
        return memo[key]

    def best_of(lags):
        per_curve = [rmses(c, lags) for c in curves]
        return lags[int(np.argmin([sum(r[k] ** 2 for r in per_curve) for k in range(lags.size)]))]

    coarse, fine = _LAG_STEPS_PCT
    best = best_of(np.arange(LAG_SEARCH_PCT[0], LAG_SEARCH_PCT[1] + coarse / 2, coarse))
    return float(np.round(best_of(np.arange(best - coarse, best + coarse + fine / 2, fine)), 6))


def common_lag_pct(curves: list[SubjectCurves]) -> float:
    """The one lag (% cycle) minimising the summed squared error of all curves (each its own offset, gain)."""
    return _best_lag(curves)


def _own_lag(curve: SubjectCurves, *, rmse_memo: dict | None = None) -> float:
    return _best_lag([curve], rmse_memo=rmse_memo)


def arm_table(gait: str, *, exclude_subjects=(), lag_pct: float | None = None) -> pd.DataFrame:
    """Per subject x speed: offset and gain at the common lag, the curve's own best lag, the fit's RMSE.

    Returns
    -------
    pandas.DataFrame
        ``subject, condition, speed_mps, speed_hat, height_m, shoulder_offset_deg, shoulder_gain_ratio,
        shoulder_lag_pct`` (the common lag), ``own_lag_pct`` (this curve's best lag),
        ``rmse_deg`` (of the form at the common lag, own thigh). ``attrs["lag_pct"]``.
    """
    curves = arm_curves(gait, exclude_subjects=exclude_subjects)
    rmse_memo: dict = {}  # the common and the own-lag searches try the same coarse lags (`_best_lag`)
    lag = _best_lag(curves, rmse_memo=rmse_memo) if lag_pct is None else float(lag_pct)
    rows = []
    for c in curves:
        offset, gain, rmse = offset_and_gain(c, lag)
        rows.append({"subject": c.subject, "condition": c.condition, "speed_mps": c.speed_mps,
                     "speed_hat": c.speed_hat, "height_m": c.height_m, "shoulder_offset_deg": offset,
                     "shoulder_gain_ratio": gain, "shoulder_lag_pct": lag,
                     "own_lag_pct": _own_lag(c, rmse_memo=rmse_memo),
                     "rmse_deg": rmse})
    out = pd.DataFrame(rows)
    out.attrs["lag_pct"] = lag
    return out


@dataclass(frozen=True)
class ArmFit:
    """Fits of `ARM_PARAMETERS` in dimensionless speed, and the table they were made from."""

    fits: dict
    table: pd.DataFrame

    def at(self, speed_hat: float) -> dict:
        """Offset (deg), gain and lag (% cycle) at a dimensionless speed."""
        return {name: float(fit.fit(speed_hat)) for name, fit in self.fits.items()}


def fit_arm(gait: str, *, exclude_subjects=()) -> ArmFit:
    """Fit the arm swing's offset, gain and lag.

    Offset and gain as polynomials in dimensionless speed (degree by leave-one-subject-out error),
    the lag as a constant (degree 0; its prediction interval from the curves' own best lags).

    Returns
    -------
    ArmFit
        ``fits``: `ARM_PARAMETERS` -> `gaitdata.pipeline.fitting.CrossValidatedFit`.
    """
    table = arm_table(gait, exclude_subjects=exclude_subjects)
    x, units = table["speed_hat"].to_numpy(float), table["subject"].to_numpy()
    fits = {name: fit_by_cross_validation(x, table[name].to_numpy(float), units, degrees=ARM_DEGREES)
            for name in ARM_PARAMETERS[:2]}
    lag = table.attrs["lag_pct"]
    own = table["own_lag_pct"].to_numpy(float)
    # The common lag as a constant whose residuals are the curves' own best lags about it (a fit of
    # the lag itself would have none): its statistics and prediction show how the lag varies.
    residuals = own - lag
    spread = float(np.sqrt(np.sum(residuals**2) / max(own.size - 1, 1)))
    constant = PolynomialFit(np.array([lag]), np.array([[spread**2 / own.size]]), int(own.size), 0.0, spread,
                             residuals, float(x.min()), float(x.max()))
    fits["shoulder_lag_pct"] = CrossValidatedFit(
        constant, {0: float(np.sqrt(np.mean((own - lag) ** 2)))},
        prediction_interval(constant, x, units, residual_sd=spread,
                            method="lag fitted to all curves at once; residual_sd = SD of each curve's own best lag"))
    return ArmFit(fits, table)


def arm_cycle(fit: ArmFit, speed_hat: float, cycle_pct, thigh_deg) -> np.ndarray:
    """Form (A) over one cycle: the shoulder (deg) from the opposite leg's thigh (deg) at ``cycle_pct``."""
    values = fit.at(speed_hat)
    pct = np.asarray(cycle_pct, dtype=float)
    lagged = _periodic(pct, np.asarray(thigh_deg, dtype=float), pct - values["shoulder_lag_pct"])
    return values["shoulder_offset_deg"] + values["shoulder_gain_ratio"] * lagged


def _extrema_form(train: list[SubjectCurves], degree: int):
    """Form (B): extrema polynomials and the mean normalised up/down shapes of the training curves."""
    rows = []
    s = np.linspace(0.0, 1.0, 51)
    up, down = [], []
    for c in train:
        pct, _, arm = _open(c)
        e = unwrap_extrema(arm_extrema(c.cycle_pct, c.arm_deg))
        fd, fp, ed, ep = e["shoulder_flexion_deg"], e["shoulder_flexion_pct"], e["shoulder_extension_deg"], \
            e["shoulder_extension_pct"]
        rows.append((c.speed_hat, fd, fp, ed, ep))
        up.append((_periodic(pct, arm, ep + s * (fp - ep)) - ed) / (fd - ed))
        down.append((_periodic(pct, arm, fp + s * (ep + 100 - fp)) - fd) / (ed - fd))
    rows = np.array(rows)
    polys = [np.polynomial.polynomial.polyfit(rows[:, 0], rows[:, k], degree) for k in (1, 2, 3, 4)]
    return polys, np.mean(up, axis=0), np.mean(down, axis=0)


def _extrema_cycle(form, speed_hat: float, pct) -> np.ndarray:
    polys, up, down = form
    fd, fp, ed, ep = (float(np.polynomial.polynomial.polyval(speed_hat, p)) for p in polys)
    fp = fp + 100.0 if fp <= ep else fp
    s = np.linspace(0.0, 1.0, up.size)
    times = np.r_[ep + s[:-1] * (fp - ep), fp + s[:-1] * (ep + 100 - fp)] % 100.0
    values = np.r_[ed + up[:-1] * (fd - ed), fd + down[:-1] * (ed - fd)]
    order = np.argsort(times)
    return np.interp(np.asarray(pct, dtype=float), times[order], values[order], period=100.0)


def compare_forms(gait: str) -> pd.DataFrame:
    """Leave-one-subject-out RMSE (deg) of the whole arm cycle for forms (A) and (B), degrees 0 and 1.

    Returns
    -------
    pandas.DataFrame
        One row per form, degree and thigh (``own``: the held-out curve's own thigh; ``mean``: the
        training subjects' mean thigh at that speed, as a planner would give): ``rmse_deg``
        (RMS over the held-out curves of each curve's RMSE) and ``n_subjects``.
    """
    curves = arm_curves(gait)
    subjects = sorted({c.subject for c in curves})
    errors: dict[tuple, list] = {}
    for subject in subjects:
        train = [c for c in curves if c.subject != subject]
        test = [c for c in curves if c.subject == subject]
        table = arm_table(gait, exclude_subjects=(subject,))
        mean_thigh = {c.condition: np.mean([t.thigh_deg for t in train if t.condition == c.condition], axis=0)
                      for c in test}
        for degree in ARM_DEGREES:
            polys = {n: fit_polynomial(table["speed_hat"], table[n], degree=degree) for n in ARM_PARAMETERS[:2]}
            form_b = _extrema_form(train, degree)
            for c in test:
                pct, thigh, arm = _open(c)
                for which, source in (("own", thigh), ("mean", mean_thigh[c.condition][:-1])):
                    lagged = _periodic(pct, source, pct - table.attrs["lag_pct"])
                    pred = (polys["shoulder_offset_deg"](c.speed_hat)
                            + polys["shoulder_gain_ratio"](c.speed_hat) * lagged)
                    errors.setdefault(("A", degree, which), []).append(float(np.sqrt(np.mean((pred - arm) ** 2))))
                pred = _extrema_cycle(form_b, c.speed_hat, pct)
                errors.setdefault(("B", degree, "-"), []).append(float(np.sqrt(np.mean((pred - arm) ** 2))))
    return pd.DataFrame([{"form": f, "degree": d, "thigh": t, "rmse_deg": float(np.sqrt(np.mean(np.square(e)))),
                          "n_subjects": len(subjects)} for (f, d, t), e in errors.items()])


_ARM_DATA = {
    "walk": WALKING_SUBJECTS_BASE + "; arm = acromion to elbow centre from markers",
    "run": RUNNING_THIN_BASE + "; arm = acromion to elbow centre from markers",
}


def arm_parameter_specs(gait: str) -> dict:
    """The JSON entries of `ARM_PARAMETERS` for a gait (form A), with prediction intervals.

    Parameters
    ----------
    gait : {"walk", "run"}
        A child's entries are these with ``applied_from`` = `CHILD_ARM_LABEL` (`as_child`).
    """
    fit = fit_arm(gait)
    lag = fit.table.attrs["lag_pct"]
    out = {}
    for name, cv in fit.fits.items():
        data = (f"{_ARM_DATA[gait]}; the arm opposite the stride leg, to the vertical, forward positive; "
                f"shoulder(t) = offset + gain x thigh of the opposite leg (t - lag), lag {lag:g} % fitted to all "
                f"curves at once, offset and gain per curve at that lag (least squares over the cycle), then "
                f"against dimensionless speed; {ADULT_LEG_RULE}")
        spec = parameter_spec(name, cv.fit, sources=[ARM_SOURCES[gait]], data=data, prediction=cv.prediction,
                              selection=cv.selection_text() if name != "shoulder_lag_pct" else
                              "one constant lag for the gait, fitted to all curves at once")
        out[name] = spec
    return out


def as_child(specs: dict) -> dict:
    """Arm entries labelled as the adults' applied to a child (`CHILD_ARM_LABEL`)."""
    return {name: {**spec, "applied_from": CHILD_ARM_LABEL} for name, spec in specs.items()}
