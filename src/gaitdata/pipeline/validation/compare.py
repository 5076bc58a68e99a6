"""Leave-one-subject-out comparisons of the refit set with every measured data set in ``data/raw``.

For each held-out unit (a subject, or a group for the group-mean sets) the whole coefficient
document is rebuilt WITHOUT that unit (`held_out`: the source loaders drop its rows while
`gaitdata.pipeline.export.build_document` runs; a person in two processings of one study is
dropped from both; `validation_rows` recomputes only the fits of the unit's study,
`gaitdata.pipeline.validation.incremental`), read by the runtime `GaitModel`, and asked at the unit's own speed and
size (`predict`). Compared (`unit_comparisons`): step length and step frequency, every hip,
knee and shoulder extremum and its % cycle, and the whole hip, knee and shoulder cycles (RMSE
without a shift and after the best circular shift). The tolerance of each comparison is one
between-subject SD of the same quantity from the data (`Unit.tolerance`; how per data set in
`DATASETS`). `summary_table` pools the held-out units of a data set per quantity: the RMS error
against the RMS tolerance.
"""

from __future__ import annotations

import contextlib
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ...errors import ExtrapolationWarning, SpeedDomainError
from ...model import GaitModel
from ...scaling import G_MPS2
from ...trajectory import plan_cycle
from ..export import build_document
from ..fitting import person_sd_at_speed
from . import incremental
from . import units as data

__all__ = [
    "Prediction", "held_out", "model_without", "leg_length_for", "predict", "unit_comparisons",
    "validation_rows", "refused_units", "summary_table", "coverage_table", "COVERAGE_TARGET", "cycle_rmse",
    "periodic_interp",
    "quiet_plan", "interval_share",
]

Unit = data.Unit


@contextlib.contextmanager
def held_out(unit: Unit):
    """While inside, every source loader of the unit's study returns its data without the unit."""
    patches = data.loader_patches(unit)
    saved = [(module, name, getattr(module, name)) for module, name, _ in patches]
    try:
        for module, name, replacement in patches:
            setattr(module, name, replacement)
        with incremental.holding_out(unit):
            yield
    finally:
        for module, name, original in saved:
            setattr(module, name, original)


def model_without(unit: Unit | None) -> GaitModel:
    """The runtime model of a document built without ``unit`` (all data when None)."""
    if unit is None:
        return GaitModel(build_document(), allow_unreleased_values=True)
    with held_out(unit):
        document = build_document()
    return GaitModel(document, allow_unreleased_values=True)


def leg_length_for(model: GaitModel, population: str, gait: str, height_m: float) -> float:
    """Leg length (m) of a body of ``height_m`` as the model's file says.

    The gait block's own ``leg_length_to_height_ratio`` where it has one (children), else the model set's.
    """
    refit = model.document["models"]["refit"]
    block = refit["populations"][population][gait]
    ratio = (block.get("leg_length_to_height_ratio") or refit["leg_length_to_height_ratio"])["ratio"]
    return float(ratio) * float(height_m)


def _planned_shoulder(cycle) -> tuple[np.ndarray, str]:
    """The planner's shoulder over the cycle (the left shoulder, which follows the right hip) and its rule.

    The runtime planner applies the file's arm model itself (``shoulder="data"``, the default;
    `gaitdata.trajectory.arm`): no second implementation here.
    """
    return np.asarray(cycle["shoulder_deg"], dtype=float), "planner: " + cycle.plan["shoulder_rule"]


def periodic_interp(pct, values, at_pct) -> np.ndarray:
    """Periodic linear interpolation of one cycle sampled at ``pct`` (0 <= pct < 100)."""
    return np.interp(np.asarray(at_pct, dtype=float) % 100.0, pct, values, period=100.0)


def cycle_rmse(pred_pct, pred_deg, meas_pct, meas_deg, *, max_shift_pct: float = 20.0) -> tuple[float, float, float]:
    """RMSE (deg) of a planned cycle against a measured one: (no shift, best shift, best shift in %).

    The planned cycle (closing sample included or not) is interpolated periodically at the measured
    samples (closing sample dropped), shifted by 0.1 % steps within ``max_shift_pct``; a positive
    shift means the plan is late by that much.
    """
    pp, pd_ = _open_cycle(pred_pct, pred_deg)
    mp, md = _open_cycle(meas_pct, meas_deg)
    shifts = np.round(np.arange(-max_shift_pct, max_shift_pct + 0.05, 0.1), 6)
    # Every shift at once, one row each: the same numbers as one shift at a time (elementwise
    # interpolation; each row's mean is the same pairwise sum over its contiguous samples).
    errors = np.sqrt(np.mean((periodic_interp(pp, pd_, mp[None, :] + shifts[:, None]) - md) ** 2, axis=1))
    best = int(np.argmin(errors))
    none = float(errors[int(np.argmin(np.abs(shifts)))])
    return none, float(errors[best]), float(shifts[best])


def _open_cycle(pct, deg) -> tuple[np.ndarray, np.ndarray]:
    pct, deg = np.asarray(pct, dtype=float), np.asarray(deg, dtype=float)
    if np.isclose(pct[-1] - pct[0], 100.0):
        return pct[:-1], deg[:-1]
    return pct, deg


def _circular_pct(difference) -> float:
    return float((difference + 50.0) % 100.0 - 50.0)


def quiet_plan(model: GaitModel, speed: float, **options):
    """`GaitModel.params` and `plan_cycle` at ``speed`` (m/s), without extrapolation warnings (flagged elsewhere)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return model.params(speed, **options), plan_cycle(model, speed, **options)


@dataclass
class Prediction:
    """What the model says for a unit: scalars by quantity and planned cycles by joint."""

    speed_mps: float = float("nan")
    values: dict = field(default_factory=dict)
    intervals: dict = field(default_factory=dict)
    slopes: dict = field(default_factory=dict)
    n_coefficients: dict = field(default_factory=dict)
    n_units: dict = field(default_factory=dict)
    cycles: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)


def predict(model: GaitModel, unit: Unit) -> Prediction:
    """The model at the unit's own speed and size.

    Leg length: the unit's own where it has one that is the model's landmark (none of the data sets
    here: Schreiber's measured leg is another landmark), else from its height by the file's rule,
    else the block's reference.
    """
    options = {"population": unit.population, "gait": unit.gait, "extrapolate": True}
    if unit.leg_length_m is not None:
        options["leg_length_m"] = unit.leg_length_m
    elif unit.height_m is not None:
        options["leg_length_m"] = leg_length_for(model, unit.population, unit.gait, unit.height_m)
    speed = unit.speed_mps
    if unit.speed_hat is not None:
        leg = options.get("leg_length_m") or model.leg_length_m(population=unit.population, gait=unit.gait)
        options["leg_length_m"] = leg
        speed = unit.speed_hat * float(np.sqrt(G_MPS2 * leg))
    params, cycle = quiet_plan(model, speed, **options)
    out = Prediction(speed_mps=speed)
    out.slopes = _slopes(model, speed, options, unit.dimensionless_steps)
    if unit.speed_hat is not None:  # per unit of dimensionless speed, as the group's speed SD
        per_hat = float(np.sqrt(G_MPS2 * options["leg_length_m"]))
        out.slopes = {name: slope * per_hat for name, slope in out.slopes.items()}
    block = model.document["models"]["refit"]["populations"][unit.population][unit.gait]["parameters"]
    out.n_coefficients = {name: len(spec["coefficients"]) for name, spec in block.items()}
    out.n_units = {name: spec["prediction"]["n_units"] for name, spec in block.items() if "prediction" in spec}
    leg = float(params.leg_length_m)
    intervals = params.prediction_intervals
    for name in ("step_length_m", "step_frequency_steps_per_s"):
        factor = 1.0
        if unit.dimensionless_steps:
            factor = 1.0 / leg if name == "step_length_m" else float(np.sqrt(leg / G_MPS2))
        out.values[name] = float(params[name]) * factor
        if name in intervals:
            out.intervals[name] = tuple(float(v) * factor for v in intervals[name])
    for name, value in params.items():
        if name.startswith(("hip_", "knee_")) and name.endswith(("_deg", "_pct")):
            out.values[name] = float(value)
            if name in intervals:
                out.intervals[name] = tuple(float(v) for v in intervals[name])
    pct = np.asarray(cycle["cycle_pct"], dtype=float)
    shoulder, how = _planned_shoulder(cycle)
    out.cycles = {"hip": (pct, np.asarray(cycle["hip_deg"], dtype=float)),
                  "knee": (pct, np.asarray(cycle["knee_deg"], dtype=float)),
                  "shoulder": (pct, shoulder)}
    out.values.update(data.shoulder_extrema(pct, shoulder))
    out.notes.append(f"shoulder: {how}")
    if np.any(params.extrapolated):
        out.notes.append("speed outside the model's domain (extrapolated)")
    return out


def _slopes(model: GaitModel, speed: float, options: dict, dimensionless_steps: bool) -> dict:
    """Name -> d(value)/d(speed) at ``speed`` (per m/s; steps dimensionless where the unit's are; central)."""
    step = 0.01 * speed
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        low, high = (model.params(v, **options) for v in (speed - step, speed + step))
    leg = float(low.leg_length_m)
    out = {}
    for name in low:
        factor = 1.0
        if dimensionless_steps and name in ("step_length_m", "step_frequency_steps_per_s"):
            factor = 1.0 / leg if name == "step_length_m" else float(np.sqrt(leg / G_MPS2))
        out[name] = (float(high[name]) - float(low[name])) * factor / (2.0 * step)
    return out


#: The file's parameter whose units a derived comparison counts (cycles, the arm's extrema).
_STANDS_FOR = {"hip": "hip_flexion_deg", "knee": "knee_swing_flexion_deg", "shoulder": "shoulder_gain_ratio"}


def _training_units(prediction: Prediction, name: str) -> float:
    """Units the held-out model was fitted on for a quantity (NaN where the file does not say)."""
    key = name if name in prediction.n_units else _STANDS_FOR.get(name.split("_")[0])
    return float(prediction.n_units.get(key, np.nan))


def interval_share(low: float, high: float, mean: float, sd: float) -> float:
    """Share of a normal population (``mean``, between-person ``sd``) inside ``[low, high]``."""
    from scipy import stats

    if not (np.isfinite(low) and np.isfinite(high)):
        return float("nan")
    if not sd > 0:
        return float(low <= mean <= high)
    return float(stats.norm.cdf((high - mean) / sd) - stats.norm.cdf((low - mean) / sd))


def _covered(unit: Unit, name: str, measured: float, interval, slope: float = float("nan")) -> float:
    """Whether the unit lies in the 95 % interval (a person), or the share of its people who do (a group).

    A group mean stands for its people: with the group's between-person SD at its mean speed
    (`person_sd_at_speed`, from the published SDs of the quantity and of the speed) the share of
    them inside the interval is that of a normal population.
    """
    if interval is None:
        return float("nan")
    low, high = interval
    if name.endswith("_pct"):  # circular: put the measured timing next to the interval
        measured = low + (measured - low) % 100.0 if measured < low - 50.0 or measured > high + 50.0 else measured
    if unit.group:
        spread = unit.speed_sd_mps if unit.speed_sd_mps is not None else unit.speed_hat_sd
        sd = person_sd_at_speed(float(unit.tolerance[name]), slope, spread)
        return interval_share(low, high, measured, sd)
    return float(low <= measured <= high)


def unit_comparisons(unit: Unit, prediction: Prediction) -> list[dict]:
    """One row per compared quantity: measured, predicted, error, tolerance (1 between-subject SD).

    With the 95 % prediction interval for a new person where the file has one (``interval_low``,
    ``interval_high``) and ``covered``: 1/0 for a held-out person, the expected share of its
    people for a held-out group (`_covered`), NaN without an interval.
    """
    rows = []
    base = {"dataset": unit.dataset, "unit": unit.unit_id, "population": unit.population, "gait": unit.gait,
            "speed_mps": prediction.speed_mps, "height_m": unit.height_m, "notes": "; ".join(prediction.notes)}
    for name, measured in unit.values.items():
        if name not in prediction.values or unit.tolerance.get(name) is None:
            continue
        predicted = prediction.values[name]
        error = predicted - measured
        if name.endswith("_pct"):
            error = _circular_pct(error)
        interval = prediction.intervals.get(name)
        rows.append({**base, "quantity": name, "kind": "value", "measured": measured, "predicted": predicted,
                     "error": error, "tolerance": unit.tolerance[name], "shift_pct": np.nan,
                     "n_coefficients": prediction.n_coefficients.get(name, 2),
                     "n_training_units": _training_units(prediction, name),
                     "interval_low": interval[0] if interval else np.nan,
                     "interval_high": interval[1] if interval else np.nan,
                     "covered": _covered(unit, name, measured, interval,
                                         prediction.slopes.get(name, float("nan")))})
    for joint, (mp, md) in unit.curves.items():
        if joint not in prediction.cycles or unit.curve_sd.get(joint) is None:
            continue
        none, best, shift = cycle_rmse(*prediction.cycles[joint], mp, md)
        for kind, value in (("cycle_rmse", none), ("cycle_rmse_best_shift", best)):
            rows.append({**base, "quantity": f"{joint}_cycle", "kind": kind, "measured": np.nan, "predicted": np.nan,
                         "error": value, "tolerance": unit.curve_sd[joint],
                         "shift_pct": shift if kind == "cycle_rmse_best_shift" else 0.0, "n_coefficients": 2,
                         "n_training_units": _training_units(prediction, joint), "interval_low": np.nan,
                         "interval_high": np.nan, "covered": np.nan})
    return rows


def validation_rows(datasets=None, *, progress=None) -> pd.DataFrame:
    """Every comparison of every held-out unit of every data set (one row each).

    Parameters
    ----------
    datasets : sequence of str, optional
        Keys of `DATASETS` (default all).
    progress : callable, optional
        Called with a short text per held-out unit.
    """
    with incremental.IncrementalBuilds():  # each document recomputes only its unit's study's fits
        return _validation_rows(datasets, progress)


#: Columns of `refused_units`.
REFUSED_COLUMNS = ("dataset", "unit", "population", "gait", "speed_mps", "reason")


def _validation_rows(datasets, progress) -> pd.DataFrame:
    rows, refused = [], []
    models: dict = {}  # one document per set of held-out rows (a subject's speeds share it)
    for name in datasets or data.DATASETS:
        units = data.units(name)
        n_units = len({repr(sorted(u.drop.items())) if u.drop else u.unit_id for u in units})
        for unit in units:
            key = repr(sorted(unit.drop.items())) if unit.used_by_fit else "all data"
            if key not in models:
                if progress:
                    progress(f"{name} {unit.unit_id}")
                models[key] = model_without(unit if unit.used_by_fit else None)
            try:
                prediction = predict(models[key], unit)
            except SpeedDomainError as exc:
                # The held-out model refuses this unit's speed (an extrapolation that breaks a
                # physical relation): a user would get the same refusal, so the unit is listed, not scored.
                refused.append(dict(zip(REFUSED_COLUMNS, (unit.dataset, unit.unit_id, unit.population, unit.gait,
                                                          unit.speed_mps, str(exc)))))
                continue
            for row in unit_comparisons(unit, prediction):
                if not np.isfinite(row["n_training_units"]):  # a file without prediction entries
                    row["n_training_units"] = n_units - 1 if unit.used_by_fit else n_units
                rows.append(row)
    frame = pd.DataFrame(rows)
    frame.attrs["refused"] = pd.DataFrame(refused, columns=list(REFUSED_COLUMNS))
    return frame


def refused_units(rows: pd.DataFrame) -> pd.DataFrame:
    """The held-out units whose held-out model refused their speed (`REFUSED_COLUMNS`; none: empty).

    Such a unit has no comparison rows: the model, fitted without it, would refuse a user at that
    speed too (``SpeedDomainError``: beyond what gaitdata extrapolates).
    """
    refused = rows.attrs.get("refused")
    return refused if refused is not None else pd.DataFrame(columns=list(REFUSED_COLUMNS))


def summary_table(rows: pd.DataFrame) -> pd.DataFrame:
    """Per data set, quantity and kind: the summary of the comparisons.

    n units, bias, RMS error, RMS tolerance, share of units within their own tolerance, and
    ``within`` (RMS error <= RMS tolerance).

    The floor: even the right model, fitted with p coefficients to G other subjects, predicts a new
    subject with an RMS error of about ``SD x sqrt(1 + p / G)`` (the subject's own deviation plus
    the fit's error; average leverage p / G), so ``floor`` = sqrt(1 + p / G) is the ratio these
    data allow (1.06-1.22 here: G = 4 runners, 8 walkers) and ``within_floor`` says whether the
    ratio stays under it; about 68 % of units within their own SD (``share_within``) is what the
    right model gets for normally spread subjects. ``p`` is the parameter's number of coefficients
    in the file (2 for cycles and the arm's extrema, which several parameters make).
    """
    out = []
    for (dataset, quantity, kind), d in rows.groupby(["dataset", "quantity", "kind"], sort=False):
        error = d["error"].to_numpy(float)
        tolerance = float(np.sqrt(np.mean(d["tolerance"].to_numpy(float) ** 2)))
        rmse = float(np.sqrt(np.mean(error**2)))
        p, g = float(d["n_coefficients"].max()), float(d["n_training_units"].iloc[0])
        floor = float(np.sqrt(1.0 + p / g)) if g > 0 else float("nan")
        out.append({"dataset": dataset, "quantity": quantity, "kind": kind, "n": len(d),
                    "bias": float(np.mean(error)) if kind == "value" else np.nan, "rms_error": rmse,
                    "tolerance_sd": tolerance, "ratio": rmse / tolerance if tolerance > 0 else np.nan,
                    "share_within": float(np.mean(np.abs(error) <= d["tolerance"].to_numpy(float))),
                    "within": bool(rmse <= tolerance), "floor": floor,
                    "within_floor": bool(rmse <= tolerance * floor),
                    "mean_shift_pct": float(d["shift_pct"].mean()) if kind == "cycle_rmse_best_shift" else np.nan})
    summary = pd.DataFrame(out)
    summary.attrs["refused"] = refused_units(rows)  # the units not scored, said where the summary is shown
    return summary


#: Coverage the 95 % intervals should reach per data set and population (a range: too wide is a miss too).
COVERAGE_TARGET = (0.90, 0.99)


def coverage_table(rows: pd.DataFrame) -> pd.DataFrame:
    """Coverage of the 95 % prediction intervals for a new person, per data set and population.

    ``n`` comparisons with an interval; ``coverage``: the mean of ``covered`` (held-out people
    inside their interval, or for a group the expected share of its people, from its published
    SD); ``by_kind``: the same for angles (deg), timings (% cycle) and steps; ``within_target``:
    inside `COVERAGE_TARGET`.
    """
    values = rows[rows["kind"] == "value"]
    values = values[np.isfinite(values["covered"].to_numpy(float))]
    out = []
    for (dataset, population), d in values.groupby(["dataset", "population"], sort=False):
        kind = np.where(d["quantity"].str.endswith("_pct"), "timing",
                        np.where(d["quantity"].str.endswith("_deg"), "angle", "steps"))
        coverage = float(d["covered"].mean())
        row = {"dataset": dataset, "population": population, "n": len(d), "coverage": coverage}
        for name in ("angle", "timing", "steps"):
            part = d["covered"].to_numpy(float)[kind == name]
            row[f"coverage_{name}"] = float(part.mean()) if part.size else float("nan")
        row["within_target"] = bool(COVERAGE_TARGET[0] <= coverage <= COVERAGE_TARGET[1])
        out.append(row)
    return pd.DataFrame(out)
