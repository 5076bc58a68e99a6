"""The lookup table behind the interactive page (``build/explorer.html``), and its interpolation error.

`explorer_table` samples `gaitdata.GaitModel.params` -- the very function behind ``gaitdata
params`` -- for every population and model set, at a few body heights (`HEIGHTS_CM`) and, per
height and gait, at `SPEED_POINTS` speeds spread evenly over that gait's speed domain for that
body (the domain scales with the leg length, so each height has its own speeds). The page only
interpolates this table:

- the gait is what ``gait="auto"`` chooses: walk up to the top of the walking domain, run above
  (both domain ends interpolated linearly in height), and inside the walk -> run band (`BLEND`,
  sampled like a gait over the band) the planner's blend that ``gaitdata params`` gives there,
  with its ``run_weight``; a speed outside every domain is refused, as ``gaitdata params``
  refuses it (``--extrapolate`` is not offered);
- within a gait, a speed is placed at its fraction ``u`` of the domain, each neighbouring height
  node's value is linear in ``u`` between two speed points, and the two are linear in height.

Under dynamic similarity the values are nearly linear in height at a fixed ``u`` (a length is the
leg length times a function of the dimensionless speed), so a few heights suffice. `interpolate`
is the same rule in Python; `interpolation_errors` compares it with `GaitModel.params` at the
middle of every speed interval and every height interval and gives the largest deviation per
parameter (the page prints it).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..._structure import PHYSICAL_RANGES
from ...errors import ExtrapolationWarning, GaitDataError
from ...parameters import POPULATIONS, RANGES

__all__ = ["HEIGHTS_CM", "SPEED_POINTS", "SIGNIFICANT_DIGITS", "LEG_LENGTH", "DERIVED_INPUTS", "CYCLE_PCT",
           "BLEND", "RUN_WEIGHT", "heights_cm", "explorer_table", "interpolate", "interpolation_errors"]

#: Height range (cm) per population, with nodes every 10 cm; the statures at which a model's
#: leg-length ratio changes slope (children's proportions by stature) and the middles between them
#: are added (`heights_cm`), where the leg length bends.
HEIGHTS_CM = {"adult": tuple(range(140, 211, 10)), "child": tuple(range(80, 161, 10))}
#: Speed points per gait domain and height (evenly spaced in speed, ends included).
SPEED_POINTS = 61
#: Significant digits stored in the table (far below the interpolation error).
SIGNIFICANT_DIGITS = 7
#: Not a parameter of ``gaitdata params``'s ``values`` but printed beside them.
LEG_LENGTH = "leg_length_m"
#: The values each derived value is computed from (`gaitdata.parameters.derived_values`): a derived value
#: is flagged where one of them lies outside its own data.
DERIVED_INPUTS = {
    **{name: (parts.peak, parts.trough) for name, parts in RANGES.items()},
    "stride_length_m": ("step_length_m",), "stride_frequency_hz": ("step_frequency_steps_per_s",),
    "cadence_steps_per_min": ("step_frequency_steps_per_s",),
    "step_length_times_frequency_mps": ("step_length_m", "step_frequency_steps_per_s"),
}
#: One gait cycle, % (a timing outside it is flagged: an extremum's time read beyond the cycle).
CYCLE_PCT = (0.0, 100.0)
#: The walk -> run blend, sampled over its band as a gait of its own (`gaitdata.GaitModel.params` there).
BLEND = "walk+run"
#: The blend's weight of running, printed beside its values.
RUN_WEIGHT = "run_weight"


def _round(values) -> list:
    # math.isfinite on the Python floats: np.isfinite per scalar was half of the explorer page's build
    form = f".{SIGNIFICANT_DIGITS}g"
    return [float(format(v, form)) if math.isfinite(v) else None
            for v in np.asarray(values, dtype=float).ravel().tolist()]


def _params(model, speeds, **options):
    with warnings.catch_warnings():  # outside a parameter's own data: flagged in outside_data instead
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return model.params(np.asarray(speeds, dtype=float), **options)


def _gait_node(model, population: str, model_set: str, gait: str, height_cm: float) -> dict:
    """One height node of one gait (or the blend): its domain, the values at its speed points, the data ranges."""
    blend = gait == BLEND
    leg = model.leg_length_m(population=population, model_set=model_set, gait="walk" if blend else gait,
                             height_cm=height_cm)
    if blend:
        lo, hi = model.transition_band_mps(population=population, model_set=model_set, leg_length_m=leg)
    else:
        lo, hi = model.speed_domain_mps(population=population, gait=gait, model_set=model_set, leg_length_m=leg)
    speeds = np.linspace(lo, hi, SPEED_POINTS)
    speeds[0], speeds[-1] = lo * (1 + 1e-12), hi * (1 - 1e-12)  # inside the domain's own tolerance
    params = _params(model, speeds, population=population, gait="auto" if blend else gait, model_set=model_set,
                     height_cm=height_cm)
    values = {name: _round(params[name]) for name in params}
    values[LEG_LENGTH] = _round(np.full(speeds.size, params.leg_length_m))
    if blend:
        values[RUN_WEIGHT] = _round(params.run_weight)
    intervals = {name: [_round(lo_hi[0]), _round(lo_hi[1])] for name, lo_hi in params.prediction_intervals.items()}
    return {"lo_mps": lo, "hi_mps": hi, "values": values,
            "units": dict(params.units, **{LEG_LENGTH: "m", RUN_WEIGHT: "1"}), "intervals": intervals,
            "data_mps": {name: [float(a), float(b)] for name, (a, b) in params.outside_data.items()}}


def heights_cm(model, population: str, model_set: str) -> list[float]:
    """The height nodes of one population and model set: `HEIGHTS_CM`, and where the leg-length ratio bends."""
    lo, hi = HEIGHTS_CM[population][0], HEIGHTS_CM[population][-1]
    nodes = set(map(float, HEIGHTS_CM[population]))
    blocks = model.document["models"][model_set].get("populations", {}).get(population, {})
    for block in blocks.values():
        statures = [h for h, _ in (block.get("leg_length_to_height_ratio") or {}).get("by_stature_cm", [])]
        nodes.update(statures)
        nodes.update(0.5 * (a + b) for a, b in zip(statures, statures[1:]))
    return sorted(round(h, 6) for h in nodes if lo <= h <= hi)


def _combination(model, population: str, model_set: str) -> dict:
    gaits = model.gaits(population=population, model_set=model_set)
    heights = heights_cm(model, population, model_set)
    entry = {"population": population, "model_set": model_set, "heights_cm": heights,
             "gaits": {}, "notes": [], "refused": None}
    if not gaits:
        try:  # the package's own refusal, word for word
            model.params(1.0, population=population, model_set=model_set)
        except GaitDataError as exc:
            entry["refused"] = str(exc)
        return entry
    band = len(gaits) == 2 and model.transition_band_mps(population=population, model_set=model_set) is not None
    for gait in gaits + ((BLEND,) if band else ()):
        nodes = [_gait_node(model, population, model_set, gait, h) for h in heights]
        names = sorted(set().union(*(n["values"] for n in nodes)))
        data_names = sorted(set().union(*(n["data_mps"] for n in nodes)))
        banded = sorted(set().union(*(n["intervals"] for n in nodes)))
        empty = [[None] * SPEED_POINTS] * 2
        entry["gaits"][gait] = {
            "lo_mps": _round([n["lo_mps"] for n in nodes]), "hi_mps": _round([n["hi_mps"] for n in nodes]),
            "values": {name: [n["values"].get(name, [None] * SPEED_POINTS) for n in nodes] for name in names},
            "intervals": {name: [n["intervals"].get(name, empty) for n in nodes] for name in banded},
            "data_mps": {name: [n["data_mps"].get(name) for n in nodes] for name in data_names},
            "units": {k: v for n in nodes for k, v in n["units"].items()},
        }
        if gait != BLEND:
            entry["notes"] += model.gait_notes(population=population, gait=gait, model_set=model_set)
    return entry


def explorer_table(model) -> dict:
    """The page's table: per ``"<population>/<model_set>"``, heights, and per gait domains and values.

    Parameters
    ----------
    model : gaitdata.GaitModel

    Returns
    -------
    dict
        JSON-ready: ``speed_points``, ``combinations`` (``heights_cm``; ``gaits`` -> ``lo_mps``,
        ``hi_mps`` (per height, m/s), ``values`` (name -> height x speed point), ``data_mps``
        (name -> per height the (low, high) m/s of the parameter's own data, or None), ``units``;
        ``notes``; ``refused``: the package's message where it has no model), and the
        coefficient file's ``values_version`` and ``content_sha256``.
    """
    combinations = {f"{population}/{model_set}": _combination(model, population, model_set)
                    for population in POPULATIONS for model_set in model.model_sets}
    ranges = {unit: list(lo_hi) for unit, lo_hi in PHYSICAL_RANGES.items()}
    return {"speed_points": SPEED_POINTS, "values_version": model.values_version,
            "content_sha256": model.content_sha256, "combinations": combinations,
            "derived_inputs": {k: list(v) for k, v in DERIVED_INPUTS.items()}, "physical_ranges": ranges,
            "cycle_pct": list(CYCLE_PCT)}


def _bracket(nodes, x: float) -> tuple[int, float]:
    """Index i and weight w with x = (1 - w) nodes[i] + w nodes[i + 1]."""
    i = int(np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, len(nodes) - 2))
    return i, (x - nodes[i]) / (nodes[i + 1] - nodes[i])


def _between(pair, w: float) -> float:
    return pair[0] + w * (pair[1] - pair[0])


def _domains(gaits: dict, i: int, w: float) -> dict:
    return {g: (_between(t["lo_mps"][i:i + 2], w), _between(t["hi_mps"][i:i + 2], w)) for g, t in gaits.items()}


def _choose_gait(domains: dict, speeds: np.ndarray) -> np.ndarray:
    """``gait="auto"``: the blend strictly inside its band, else walk in the walking domain, run above; "" refused."""
    gait = np.full(speeds.shape, "", dtype=object)
    walk_top = domains["walk"][1] if "walk" in domains else -np.inf
    if BLEND in domains:
        lo, hi = domains[BLEND]
        gait[(speeds > lo) & (speeds < hi)] = BLEND
    for name, (lo, hi) in domains.items():
        if name == BLEND:
            continue
        inside = (speeds >= lo) & (speeds <= hi) & ((speeds <= walk_top) if name == "walk" else (speeds > walk_top))
        gait[inside & (gait == "")] = name
    return gait


def _values(t: dict, i: int, w: float, lo: float, hi: float, speeds: np.ndarray, points: int) -> dict:
    """Linear in the domain fraction at the two height nodes i, i + 1, then linear in height."""
    u = np.clip((speeds - lo) / (hi - lo), 0.0, 1.0) * (points - 1)
    k = np.minimum(u.astype(int), points - 2)
    f = u - k
    out = {}
    for name, grid in t["values"].items():
        rows = np.array([[np.nan if v is None else v for v in grid[j]] for j in (i, i + 1)], dtype=float)
        at = rows[:, k] + f * (rows[:, k + 1] - rows[:, k])
        out[name] = at[0] + w * (at[1] - at[0])
    return out


def interpolate(table: dict, population: str, model_set: str, height_cm: float, speed_mps) -> dict | None:
    """What the page shows (the same rule as its script): gait and values, or None where it refuses.

    With an array of speeds: ``gait`` per speed ("" where refused) and values per speed (NaN there).
    """
    entry = table["combinations"][f"{population}/{model_set}"]
    heights = entry["heights_cm"]
    if entry["refused"] or not heights[0] <= height_cm <= heights[-1]:
        return None
    speeds = np.atleast_1d(np.asarray(speed_mps, dtype=float))
    i, w = _bracket(heights, height_cm)
    domains = _domains(entry["gaits"], i, w)
    gait = _choose_gait(domains, speeds)
    values: dict = {}
    for name, t in entry["gaits"].items():
        mask = gait == name
        if mask.any():
            for key, v in _values(t, i, w, *domains[name], speeds[mask], table["speed_points"]).items():
                values.setdefault(key, np.full(speeds.shape, np.nan))[mask] = v
    if np.ndim(speed_mps) == 0:
        if not gait[0]:
            return None
        return {"gait": gait[0], "values": {k: float(v[0]) for k, v in values.items() if np.isfinite(v[0])}}
    return {"gait": gait, "values": values}


def _check_points(entry: dict, gait: str, points: int) -> list[tuple[float, np.ndarray]]:
    """(height, speeds): every node height and height-interval middle, at every speed point and middle."""
    t, heights = entry["gaits"][gait], entry["heights_cm"]
    fractions = np.linspace(0.0, 1.0, 2 * points - 1)[1:-1]  # nodes and middles, ends left out (domain edges)
    out = []
    for j, h in enumerate(heights):
        out.append((float(h), t["lo_mps"][j] + fractions * (t["hi_mps"][j] - t["lo_mps"][j])))
        if j + 1 < len(heights):
            lo, hi = _between(t["lo_mps"][j:j + 2], 0.5), _between(t["hi_mps"][j:j + 2], 0.5)
            out.append((0.5 * (h + heights[j + 1]), lo + fractions * (hi - lo)))
    return out


def interpolation_errors(model, table: dict) -> dict:
    """Largest |page - gaitdata params| per parameter over the check points (see the module docstring).

    Check points: every height node and the middle of every height interval, at every speed point and
    the middle of every speed interval of each gait's domain, where ``gait="auto"`` picks that gait.

    Returns
    -------
    dict
        name -> {``max_abs_error``: float in the parameter's unit, ``max_rel_error``: float (of |value|,
        where |value| > 1e-6), ``unit``: str, ``points``: int, ``where``: str}.
    """
    errors: dict = {}
    for entry in table["combinations"].values():
        population, model_set = entry["population"], entry["model_set"]
        for gait, t in entry["gaits"].items():
            for height, speeds in _check_points(entry, gait, table["speed_points"]):
                shown = interpolate(table, population, model_set, height, speeds)
                keep = shown["gait"] == gait  # a point the auto rule gives to the other gait is checked there
                if not keep.any():
                    continue
                exact = _params(model, speeds[keep], population=population, gait="auto" if gait == BLEND else gait,
                                model_set=model_set, height_cm=height)
                for name in t["values"]:
                    values = shown["values"][name]
                    truth = (np.full(int(keep.sum()), exact.leg_length_m) if name == LEG_LENGTH else
                             np.asarray(exact.run_weight, dtype=float) if name == RUN_WEIGHT else
                             np.asarray(exact[name], dtype=float))
                    _record(errors, name, t["units"].get(name, ""), values[keep], truth, speeds[keep],
                            f"{population} {model_set} {gait}, {height:g} cm")
    return errors


def _record(errors: dict, name: str, unit: str, values, truth, speeds, where: str) -> None:
    e = errors.setdefault(name, {"max_abs_error": 0.0, "max_rel_error": 0.0, "unit": unit, "points": 0, "where": ""})
    ok = np.isfinite(values) & np.isfinite(truth)
    if not ok.any():
        return
    difference = np.abs(values[ok] - truth[ok])
    e["points"] += int(ok.sum())
    worst = int(np.argmax(difference))
    if difference[worst] > e["max_abs_error"]:
        e["max_abs_error"], e["where"] = float(difference[worst]), f"{where}, {speeds[ok][worst]:.4g} m/s"
    big = np.abs(truth[ok]) > 1e-6
    if big.any():
        e["max_rel_error"] = max(e["max_rel_error"], float((difference[big] / np.abs(truth[ok][big])).max()))
