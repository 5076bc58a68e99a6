"""Structural and physical checks of a parsed coefficient document (no jsonschema; see `gaitdata.document`).

Every check raises `CoefficientFileError` naming the file, where in the document the problem is
(a ``/``-separated path) and what would be valid. The checks cover what the runtime relies on:
types and shapes, finite numbers, ordered positive speed domains, physically sensible values of
every parameter over its own domain (its exact lowest and highest value), the leg-length ratio, and the
trajectory templates.
"""

from __future__ import annotations

import math
import re
import sys
from typing import NoReturn, TypeGuard

import numpy as np

from .errors import CoefficientFileError
from .parameters import GAITS, JOINT_EXTREMA, PHYSICAL_RANGES, POPULATIONS
from .scaling import G_MPS2, polyval

__all__ = ["PHYSICAL_RANGES", "LEG_RATIO_RANGE", "check_top_level", "check_models", "check_templates"]

#: Leg length / body height ratios accepted (human proportions, toddlers to adults; stated bounds).
LEG_RATIO_RANGE = (0.3, 0.7)
#: Reference leg lengths accepted, m (the runtime's plausible body sizes).
LEG_LENGTH_RANGE_M = (0.25, 1.35)

_VARIABLES = ("speed_mps", "dimensionless_speed")
_SCALINGS = ("length", "frequency", "none")
_UNITS = tuple(PHYSICAL_RANGES)
_SHA256 = re.compile(r"^[0-9a-f]{64}$")
_VERSION = re.compile(r"^\d+\.\d+\.\d+$")


def _fail(path, where: str, problem: str) -> NoReturn:
    raise CoefficientFileError(f"{path}: {where}: {problem}")


def _is_number(value: object) -> TypeGuard[float]:
    """A finite int or float that a float can hold (an integer beyond 1.8e308 cannot)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    if isinstance(value, int):
        return -sys.float_info.max <= value <= sys.float_info.max
    return math.isfinite(value)


def _check_interval(path, where: str, value, *, low: float = 0.0) -> tuple[float, float]:
    if not (isinstance(value, list) and len(value) == 2 and all(_is_number(v) for v in value)
            and low <= value[0] < value[1]):
        _fail(path, where, f"{value!r} is not [low, high] with {low:g} <= low < high")
    return float(value[0]), float(value[1])


def check_top_level(path, document: dict) -> None:
    """Types of the top-level fields: versions, writer, inputs, hash, default model set."""
    for key in ("values_version", "schema_version"):
        if not isinstance(document.get(key), str) or not _VERSION.match(document[key]):
            _fail(path, key, f"{document.get(key)!r} is not a version like 1.2.3")
    written_by = document.get("written_by")
    if not (isinstance(written_by, dict) and written_by.get("package") == "gaitdata"
            and isinstance(written_by.get("version"), str) and len(written_by) == 2):
        _fail(path, "written_by", 'must be {"package": "gaitdata", "version": "<text>"}')
    inputs = document.get("inputs")
    if not isinstance(inputs, list) or not all(
            isinstance(i, dict) and isinstance(i.get("path"), str) and isinstance(i.get("sha256"), str)
            and _SHA256.match(i["sha256"]) for i in inputs):
        _fail(path, "inputs", "must be a list of {path, sha256} with 64 hex digits")
    if not isinstance(document.get("content_sha256"), str) or not _SHA256.match(document["content_sha256"]):
        _fail(path, "content_sha256", "must be 64 hex digits")
    if document.get("default_model") not in (document.get("models") or {}):
        _fail(path, "default_model", f"{document.get('default_model')!r} is not one of the file's model sets")


def _values_over_domain(spec: dict, block_domain: tuple[float, float], leg: float):
    """The lowest and highest value (in its unit) of the parameter over its gait block's domain and its own.

    `GaitModel.params` evaluates a parameter over the whole block domain (flagging the speeds outside
    its own data), so both are checked. A polynomial's extrema on an interval lie at its ends or
    where its derivative is 0: the real roots of the derivative inside the interval (closed form up
    to degree 2, the companion matrix's eigenvalues beyond), so the whole domain is checked, not a
    few samples of it.
    """
    if spec["variable"] == "dimensionless_speed":
        lo, hi = (v / math.sqrt(G_MPS2 * leg) for v in block_domain)
    else:
        lo, hi = block_domain
    if "domain" in spec:
        lo, hi = min(lo, spec["domain"][0]), max(hi, spec["domain"][1])
    coefficients = [float(c) for c in spec["coefficients"]]
    points = [float(lo), float(hi)]
    derivative = [k * c for k, c in enumerate(coefficients)][1:]
    while derivative and derivative[-1] == 0.0:
        derivative.pop()
    if len(derivative) == 2:
        points.append(-derivative[0] / derivative[1])
    elif len(derivative) > 2:
        with np.errstate(all="ignore"):
            roots = np.polynomial.polynomial.polyroots(derivative)
        points += [float(r.real) for r in np.atleast_1d(roots) if abs(r.imag) <= 1e-9 * max(1.0, abs(r.real))]
    with np.errstate(all="ignore"):
        values = [polyval(coefficients, x) for x in points if lo <= x <= hi]
    # A dimensionless value in its unit for the reference body (as params gives it there).
    scale = {"length": leg, "frequency": math.sqrt(G_MPS2 / leg)}.get(spec["scaling"], 1.0) \
        if spec["variable"] == "dimensionless_speed" else 1.0
    return [min(values) * scale, max(values) * scale]


def _check_parameter(path, where: str, spec, block_domain, leg, *, physical: bool = True) -> None:
    if not isinstance(spec, dict):
        _fail(path, where, "must be an object")
    for key, allowed in (("variable", _VARIABLES), ("scaling", _SCALINGS), ("unit", _UNITS)):
        if spec.get(key) not in allowed:
            _fail(path, f"{where}/{key}", f"{spec.get(key)!r} is not one of {', '.join(allowed)}")
    coefficients = spec.get("coefficients")
    if not isinstance(coefficients, list) or not 1 <= len(coefficients) <= 8 or \
            not all(_is_number(c) for c in coefficients):
        _fail(path, f"{where}/coefficients", "must be a list of 1 to 8 finite numbers")
    if "domain" in spec:
        _check_interval(path, f"{where}/domain", spec["domain"], low=-math.inf)
    if spec.get("prediction"):
        _check_prediction(path, f"{where}/prediction", spec["prediction"], len(coefficients), spec["unit"])
    if not physical:
        return
    lo, hi = PHYSICAL_RANGES[spec["unit"]]
    for value in _values_over_domain(spec, block_domain, leg):
        if not lo <= value <= hi:
            _fail(path, where, f"gives {value:.6g} {spec['unit']} inside its domain; physical values lie in "
                               f"{lo:g}-{hi:g} {spec['unit']}")


def _check_prediction(path, where: str, prediction, size: int, unit: str) -> None:
    """A prediction record: a t quantile, a residual SD within the unit's span, a size x size covariance.

    The bounds keep the interval arithmetic finite: a t quantile of a 95 % interval is 12.7 at one
    degree of freedom (0 < t <= 1000 here), an SD wider than the physical range is not a fit, and
    covariance entries beyond 1e12 (in the coefficients' units squared) would overflow the interval.
    """
    if not isinstance(prediction, dict):
        _fail(path, where, "must be an object")
    lo, hi = PHYSICAL_RANGES[unit]
    for key, low, high in (("t_quantile", 0.0, 1000.0), ("residual_sd", 0.0, hi - lo)):
        value = prediction.get(key)
        if not (_is_number(value) and low <= value <= high):
            _fail(path, f"{where}/{key}", f"{value!r} is not a number in {low:g}-{high:g}")
    covariance = prediction.get("covariance")
    if not (isinstance(covariance, list) and len(covariance) == size and all(
            isinstance(row, list) and len(row) == size and all(_is_number(c) and abs(c) <= 1e12 for c in row)
            for row in covariance)):
        _fail(path, f"{where}/covariance", f"must be a {size} x {size} list of numbers within +-1e12 "
                                           "(one row and column per coefficient)")


def _check_ratio(path, where: str, ratio) -> None:
    """A leg-length ratio: a number in `LEG_RATIO_RANGE`, and optionally a table of (height cm, ratio)."""
    if not (isinstance(ratio, dict) and _is_number(ratio.get("ratio"))
            and LEG_RATIO_RANGE[0] <= ratio["ratio"] <= LEG_RATIO_RANGE[1]):
        _fail(path, where, f"ratio must be a number in {LEG_RATIO_RANGE[0]:g}-{LEG_RATIO_RANGE[1]:g}")
    table = ratio.get("by_stature_cm")
    if table is not None and not (
            isinstance(table, list) and table and all(
                isinstance(row, list) and len(row) == 2 and _is_number(row[0]) and 30 <= row[0] <= 250
                and _is_number(row[1]) and LEG_RATIO_RANGE[0] <= row[1] <= LEG_RATIO_RANGE[1] for row in table)
            and all(a[0] < b[0] for a, b in zip(table, table[1:]))):
        _fail(path, f"{where}/by_stature_cm", "must be rows [height cm, ratio] with heights increasing")


def _check_gait_block(path, where: str, block, *, physical: bool = True) -> None:
    if not isinstance(block, dict):
        _fail(path, where, "must be an object")
    if "leg_length_to_height_ratio" in block:
        _check_ratio(path, f"{where}/leg_length_to_height_ratio", block["leg_length_to_height_ratio"])
    domain = _check_interval(path, f"{where}/speed_domain_mps", block.get("speed_domain_mps"), low=1e-9)
    leg = block.get("reference_leg_length_m")
    if not (_is_number(leg) and LEG_LENGTH_RANGE_M[0] <= leg <= LEG_LENGTH_RANGE_M[1]):
        _fail(path, f"{where}/reference_leg_length_m",
              f"{leg!r} is not a leg length in {LEG_LENGTH_RANGE_M[0]:g}-{LEG_LENGTH_RANGE_M[1]:g} m")
    parameters = block.get("parameters")
    if not isinstance(parameters, dict) or not parameters:
        _fail(path, f"{where}/parameters", "must be a non-empty object")
    for name, spec in parameters.items():
        _check_parameter(path, f"{where}/parameters/{name}", spec, domain, leg, physical=physical)


def check_models(path, models, *, physical_sets=None) -> None:
    """Model sets: populations, gait blocks, parameters, the leg-length ratio.

    Parameters
    ----------
    path : str or Path
        For messages.
    models : object
        The document's ``models``.
    physical_sets : collection of str, optional
        Model sets whose parameters must also make physical sense over their domains (default all);
        the others are checked for structure (types, shapes, finite numbers) alone.
    """
    if not isinstance(models, dict) or not {"yi2013", "refit"} <= set(models):
        _fail(path, "models", "must hold the model sets yi2013 and refit")
    for name, model_set in models.items():
        if not isinstance(model_set, dict) or not isinstance(model_set.get("populations"), dict):
            _fail(path, f"models/{name}", "must be an object with populations")
        if model_set.get("leg_length_to_height_ratio") is not None:
            _check_ratio(path, f"models/{name}/leg_length_to_height_ratio", model_set["leg_length_to_height_ratio"])
        for population, gaits in model_set["populations"].items():
            where = f"models/{name}/populations/{population}"
            if population not in POPULATIONS or not isinstance(gaits, dict):
                _fail(path, where, f"population must be one of {', '.join(POPULATIONS)}")
            for gait, block in gaits.items():
                if gait not in GAITS:
                    _fail(path, f"{where}/{gait}", f"gait must be one of {', '.join(GAITS)}")
                _check_gait_block(path, f"{where}/{gait}", block,
                                  physical=physical_sets is None or name in physical_sets)


def _check_template(path, where: str, template, segment_points: int) -> None:
    if not isinstance(template, dict) or not isinstance(template.get("id"), str):
        _fail(path, where, "must be an object with an id")
    speed_hat = template.get("dimensionless_speed")
    if not (_is_number(speed_hat) and 0 < speed_hat < 5):
        _fail(path, f"{where}/dimensionless_speed", f"{speed_hat!r} is not a dimensionless speed in (0, 5)")
    joints = template.get("joints")
    if not isinstance(joints, dict) or set(joints) != set(JOINT_EXTREMA):
        _fail(path, f"{where}/joints", f"must hold {', '.join(JOINT_EXTREMA)}")
    for joint, names in JOINT_EXTREMA.items():
        entry = joints[joint]
        extrema = entry.get("extrema") if isinstance(entry, dict) else None
        if not isinstance(extrema, list) or (
                [e.get("name") if isinstance(e, dict) else None for e in extrema] != list(names)):
            _fail(path, f"{where}/joints/{joint}/extrema", f"must list {', '.join(names)} in that order")
        for e in extrema:
            if not (_is_number(e.get("pct")) and _is_number(e.get("deg")) and -50 <= e["pct"] <= 150
                    and -90 <= e["deg"] <= 180):
                _fail(path, f"{where}/joints/{joint}/extrema", f"{e!r} is not a % cycle and angle")
        segments = entry.get("segments")
        if not (isinstance(segments, list) and len(segments) == len(names) and all(
                isinstance(row, list) and len(row) == segment_points
                and all(_is_number(v) and -1 <= v <= 2 for v in row)
                for row in segments)):
            _fail(path, f"{where}/joints/{joint}/segments",
                  f"must be {len(names)} lists of {segment_points} numbers of the normalised shape (0 to 1)")


def check_templates(path, templates, *, segment_points: int, format_id: str, major_version: str) -> None:
    """The trajectory templates: format, version, segment size, each template's extrema and shapes."""
    where = "trajectory_templates"
    if not isinstance(templates, dict) or templates.get("format") != format_id:
        _fail(path, where, f"format must be {format_id!r}")
    if str(templates.get("version", "")).split(".")[0] != major_version:
        _fail(path, f"{where}/version", f"{templates.get('version')!r} is not {major_version}.x")
    if templates.get("segment_points") != segment_points or isinstance(templates.get("segment_points"), bool):
        _fail(path, f"{where}/segment_points", f"{templates.get('segment_points')!r} is not {segment_points}")
    gaits = templates.get("gaits")
    if not isinstance(gaits, dict) or not gaits or not set(gaits) <= set(GAITS):
        _fail(path, f"{where}/gaits", f"must hold one or more of {', '.join(GAITS)}")
    for gait, block in gaits.items():
        listed = block.get("templates") if isinstance(block, dict) else None
        if not isinstance(listed, list) or not listed:
            _fail(path, f"{where}/gaits/{gait}/templates", "must be a non-empty list")
        for k, template in enumerate(listed):
            _check_template(path, f"{where}/gaits/{gait}/templates/{k}", template, segment_points)
