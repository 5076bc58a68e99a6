"""The numbers the report's first page shows: parameters at the test scenarios, and Tables 1 and 2 beside the refit.

Everything comes from the coefficient JSON through `gaitdata.GaitModel` (the same numbers as
``gaitdata params``), so the page and the command line cannot disagree.

- `scenario_table`: the parameters of an adult (1.80 m) and a child (1.154 m) at 3, 5 and 8
  km/h, published (``yi2013``) against refit with the refit's 95 % prediction interval of a new
  person's value (`gaitdata.GaitParameters.prediction_intervals`; derived values have none).
  Both sets are scaled to the body height by dynamic similarity; the published set has no child.
- `paper_tables`: every row of Tables 1 and 2 as printed, as used (X in m/s, errata), and the
  refit beside it (in dimensionless speed, and DERIVED in m/s at the 169 cm reference adult),
  with both evaluated at one speed.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

from ...errors import ExtrapolationWarning, GaitDataError
from ...parameters import HIP_EXTREMA, KNEE_EXTREMA
from .summaries import coefficients_in_mps

__all__ = ["SCENARIOS", "SCENARIO_SPEEDS_KMH", "SCENARIO_PARAMETERS", "PREDICTION_INTERVAL", "CHECK_SPEEDS_MPS",
           "Scenario", "ScenarioColumn", "scenario_table", "PaperRow", "paper_tables", "polynomial_text",
           "DIMENSIONLESS_OUTPUT"]

#: Populations and body heights (cm) of the test scenarios (Euro NCAP adult and child targets).
SCENARIOS: tuple[tuple[str, float], ...] = (("adult", 180.0), ("child", 115.4))

#: Speeds (km/h) of the scenarios (products offer presets of 3, 5 and 8 km/h).
SCENARIO_SPEEDS_KMH: tuple[float, ...] = (3.0, 5.0, 8.0)

#: The rows of the scenario table, in order.
SCENARIO_PARAMETERS: tuple[str, ...] = (
    "step_length_m", "step_frequency_steps_per_s", "cadence_steps_per_min",
    *(f"{name}_{kind}" for name in HIP_EXTREMA + KNEE_EXTREMA for kind in ("deg", "pct")),
    "hip_range_deg", "thigh_range_deg", "knee_stance_range_deg", "knee_swing_range_deg",
)

#: What a prediction-interval cell says for a value without an interval (derived, or published).
PREDICTION_INTERVAL = "none"

#: Speed (m/s) at which each table's published and refitted values are shown side by side.
CHECK_SPEEDS_MPS = {"walk": 1.2, "run": 3.2}

_MODEL_SETS = ("yi2013", "refit")

#: The order of the rows of Tables 1 and 2 (the paper's: steps, then each joint's range, angles, timing).
_PAPER_ORDER = ("step_length_m", "step_frequency_steps_per_s") + tuple(
    f"{joint}_{part}" for joint in ("hip", "knee_stance", "knee_swing")
    for part in ("range_deg", "flexion_deg", "extension_deg", "flexion_pct", "extension_pct"))


@dataclass
class ScenarioColumn:
    """One speed and model set: the gait it uses, its values (by parameter), or why there are none."""

    speed_kmh: float
    model_set: str
    gait: str = ""
    values: dict = field(default_factory=dict)
    absent: str = ""
    notes: list = field(default_factory=list)
    provenance: dict = field(default_factory=dict)
    intervals: dict = field(default_factory=dict)
    outside_data: dict = field(default_factory=dict)


@dataclass
class Scenario:
    """One population and body height: its columns (speed x model set) and the units of the rows."""

    population: str
    height_cm: float
    columns: list
    units: dict


def scenario_table(model, *, scenarios=SCENARIOS, speeds_kmh=SCENARIO_SPEEDS_KMH) -> list[Scenario]:
    """Parameters at every scenario, published and refitted (what ``gaitdata params`` answers).

    Parameters
    ----------
    model : gaitdata.GaitModel
    scenarios : sequence of (str, float)
        Population and body height (cm).
    speeds_kmh : sequence of float

    Returns
    -------
    list of Scenario
        A column per speed and model set; a set that cannot answer (no child model, a speed
        outside every domain) has ``absent`` saying why, in the model's words.
    """
    result = []
    for population, height_cm in scenarios:
        columns, units = [], {}
        for kmh in speeds_kmh:
            for model_set in _MODEL_SETS:
                column = ScenarioColumn(kmh, model_set)
                try:
                    with warnings.catch_warnings(record=True) as caught:  # said on the page, not on stderr
                        warnings.simplefilter("always", ExtrapolationWarning)
                        p = model.params(kmh / 3.6, population=population, height_cm=height_cm,
                                         model_set=model_set)
                except GaitDataError as exc:
                    column.absent = str(exc)
                else:
                    column.notes.extend(f"{model_set} at {kmh:g} km/h: {w.message}" for w in caught)
                    column.outside_data = {name: tuple(map(float, lo_hi)) for name, lo_hi in p.outside_data.items()}
                    weight = float(p.run_weight)
                    column.gait = p.gait + (f" (run weight {weight:.2f})" if 0.0 < weight < 1.0 else "")
                    column.values = {name: p[name] for name in SCENARIO_PARAMETERS if name in p}
                    column.provenance = {name: p.provenance.get(name, "") for name in column.values}
                    column.intervals = {name: tuple(map(float, lo_hi)) for name, lo_hi in p.prediction_intervals.items()
                                        if name in column.values}
                    units.update({name: p.units[name] for name in column.values})
                    for gait in (("walk", "run") if 0.0 < weight < 1.0 else (p.gait,)):
                        column.notes.extend(model.gait_notes(population=population, gait=gait, model_set=model_set))
                    if 0.0 < weight < 1.0:
                        column.notes.append(f"{model_set} at {kmh:g} km/h: inside the walk -> run band the values are "
                                            f"the planner's blend, {weight:.0%} running (the motion planned there)")
                columns.append(column)
        result.append(Scenario(population, height_cm, columns, units))
    return result


def polynomial_text(coefficients, variable: str, *, digits: int = 4) -> str:
    """``c0 + c1·x + c2·x²`` with ``digits`` significant digits (ascending coefficients)."""
    powers = {0: "", 1: "", 2: "²", 3: "³", 4: "⁴"}
    terms = []
    for k, c in enumerate(coefficients):
        value = f"{abs(float(c)):.{digits}g}"
        body = value if k == 0 else f"{value}·{variable}{powers.get(k, f'^{k}')}"
        sign = "-" if float(c) < 0 else "+"
        terms.append(body if not terms and sign == "+" else (f"-{body}" if not terms else f" {sign} {body}"))
    return "".join(terms)


@dataclass
class PaperRow:
    """One row of Table 1 or 2: as printed, as used, its errata, the refit beside it, both at one speed."""

    table: int
    parameter: str
    unit: str
    printed: str
    printed_x_unit: str
    used: str
    errata: list
    refit_dimensionless: str
    refit_mps: str
    refit_domain_mps: str
    refit_statistics: str
    check_speed_mps: float
    published_value: float | None
    refit_value: float | None
    refit_origin: str


#: What a refit polynomial in dimensionless speed gives, by how its parameter scales (Hof 1996).
DIMENSIONLESS_OUTPUT = {"length": "s / L", "frequency": "f √(L / g)"}


def _output(name: str, unit: str, scaling: str) -> str:
    """What the dimensionless polynomial of ``name`` gives: s / L, f √(L/g), or the value in its unit."""
    return DIMENSIONLESS_OUTPUT.get(scaling, f"{name} ({unit})")


def _refit_columns(spec: dict | None, leg_length_m: float, domain_mps, *, name: str, unit: str,
                   origin: str) -> tuple[str, str, str, str]:
    """The refit's polynomial in dimensionless speed, in m/s at ``leg_length_m``, its domain and statistics.

    Each polynomial says what it gives (``s / L = ...``; ``step_length_m (m) = ...``). A parameter
    the refit has no polynomial for says what ``gaitdata params`` gives instead: a value derived
    from the refit's extrema (a range: flexion - extension) or the published set's.
    """
    if spec is None:
        if origin == "derived":
            text = "no polynomial: derived from the refit's extrema (flexion - extension at the speed)"
        else:
            text = "not refitted: gaitdata params answers from the published set"
        return text, "", "", ""
    coefficients = spec["coefficients"]
    if spec.get("variable") == "dimensionless_speed":
        scaling = spec.get("scaling", "none")
        dimensionless = (f"{_output(name, unit, scaling)} = " + polynomial_text(coefficients, "v̂")
                         + "  (v̂ = v / √(gL))")
        mps = f"{name} ({unit}) = " + polynomial_text(coefficients_in_mps(coefficients, scaling, leg_length_m), "v")
    else:
        dimensionless, mps = "", f"{name} ({unit}) = " + polynomial_text(coefficients, "v")
    stats = spec.get("statistics", {})
    statistics = f"n = {stats['n']}, R² = {stats['r_squared']:.3f}" if "n" in stats else ""
    return dimensionless, mps, f"{domain_mps[0]:.2f}-{domain_mps[1]:.2f} m/s", statistics


def _value(model, speed_mps: float, parameter: str, gait: str, model_set: str) -> tuple[float | None, str]:
    try:
        p = model.params(speed_mps, population="adult", gait=gait, model_set=model_set)
    except GaitDataError:
        return None, ""
    return (p[parameter], p.provenance.get(parameter, "")) if parameter in p else (None, "")


def paper_tables(model) -> list[PaperRow]:
    """Every row of Tables 1 (adult walk) and 2 (adult run) beside the refit, at the reference adult.

    Parameters
    ----------
    model : gaitdata.GaitModel

    Returns
    -------
    list of PaperRow
        In the order of the JSON's published parameters, Table 1 first.
    """
    document = model.document
    rows = []
    for table, gait in ((1, "walk"), (2, "run")):
        published = document["models"]["yi2013"]["populations"]["adult"][gait]["parameters"]
        refit_block = document["models"]["refit"]["populations"]["adult"].get(gait, {})
        leg = refit_block.get("reference_leg_length_m", model.leg_length_m(population="adult", gait=gait))
        domain = model.speed_domain_mps(population="adult", gait=gait)
        speed = CHECK_SPEEDS_MPS[gait]
        for name in sorted(published, key=lambda n: (_PAPER_ORDER.index(n) if n in _PAPER_ORDER else 99, n)):
            spec = published[name]
            printed = spec.get("printed", {})
            refit_spec = refit_block.get("parameters", {}).get(name)
            published_value, _ = _value(model, speed, name, gait, "yi2013")
            refit_value, origin = _value(model, speed, name, gait, "refit")
            refit_text = _refit_columns(refit_spec, leg, domain, name=name, unit=spec.get("unit", ""), origin=origin)
            rows.append(PaperRow(
                table, name, spec.get("unit", ""),
                " ".join(x for x in (printed.get("row", ""), printed.get("label", "")) if x) + ": "
                + printed.get("equation", ""), printed.get("x_unit", ""),
                polynomial_text(spec["coefficients"], "v"), list(spec.get("errata", [])),
                *refit_text, speed, published_value, refit_value, origin))
    return rows
