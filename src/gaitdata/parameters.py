"""The one table of gait parameter names, units, scaling, definitions, ranges and derived quantities.

Naming rule (checked by `check_name`): every parameter name ends in its unit, ``_m`` (metres),
``_steps_per_s`` (steps per second), ``_deg`` (degrees), ``_pct`` (% of the gait cycle, 0 =
heel contact of the leg), ``_hz`` (strides per second), ``_steps_per_min``, ``_mps``
(metres per second) and ``_ratio`` (dimensionless, unit ``"1"``). Angles: hip = thigh angle to
the vertical (the mannequin has no pelvis) unless the name says ``hip_range_deg`` (Table 1's
hip-*joint* range, thigh to pelvis); knee = knee flexion; flexion positive.

How a quantity scales with leg length L under dynamic similarity (Hof 1996, `gaitdata.scaling`)
follows from its unit: lengths with L, frequencies with sqrt(g / L), angles and % cycle not at
all (`SCALING_BY_UNIT`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

__all__ = [
    "PHYSICAL_RANGES", "STEP_PRODUCT_TOLERANCE", "ANGLE_ORDER", "TIMING_ORDER", "physical_problems",
    "POPULATIONS", "GAITS", "GAIT_CHOICES", "KMH_PER_MPS",
    "HIP_EXTREMA", "KNEE_EXTREMA", "JOINT_EXTREMA", "EXTREMA_PARAMETERS", "STEP_PARAMETERS", "ARM_PARAMETERS",
    "UNIT_BY_SUFFIX", "SCALING_BY_UNIT", "DEFINITIONS", "Range", "RANGES", "DERIVED_UNITS",
    "unit_of", "scaling_of", "definition", "check_name", "derived_values",
]

#: Populations and gaits a coefficient file may hold.
POPULATIONS = ("adult", "child")
GAITS = ("walk", "run")
GAIT_CHOICES = ("auto", *GAITS)
#: km/h per m/s.
KMH_PER_MPS = 3.6

#: Hip and knee extrema (control points of Yi et al. 2013, Figure 3), in their physiological
#: order round the cycle (the canonical order of `gaitdata.trajectory`).
HIP_EXTREMA = ("hip_flexion", "hip_extension")
KNEE_EXTREMA = ("knee_stance_flexion", "knee_stance_extension", "knee_swing_flexion", "knee_swing_extension")
JOINT_EXTREMA: dict[str, tuple[str, ...]] = {"hip": HIP_EXTREMA, "knee": KNEE_EXTREMA}
#: ``<extremum>_deg`` and ``<extremum>_pct`` of every extremum, angles first, in Table 2's order.
EXTREMA_PARAMETERS: tuple[str, ...] = tuple(
    f"{name}_{unit}" for unit in ("deg", "pct") for name in (*HIP_EXTREMA, *KNEE_EXTREMA)
)
STEP_PARAMETERS: tuple[str, ...] = ("step_length_m", "step_frequency_steps_per_s")
#: The measured arm swing: shoulder(t) = offset + gain x thigh of the opposite leg (t - lag).
ARM_PARAMETERS: tuple[str, ...] = ("shoulder_offset_deg", "shoulder_gain_ratio", "shoulder_lag_pct")

#: Name suffix -> unit (longest suffixes first, so that ``_steps_per_s`` wins over ``_s``).
UNIT_BY_SUFFIX: dict[str, str] = {
    "_steps_per_min": "steps/min",
    "_steps_per_s": "steps/s",
    "_mps": "m/s",
    "_deg": "deg",
    "_pct": "%cycle",
    "_hz": "Hz",
    "_ratio": "1",
    "_m": "m",
}
#: Unit -> how a value of it scales with leg length (`gaitdata.scaling`).
SCALING_BY_UNIT: dict[str, str] = {
    "m": "length", "steps/s": "frequency", "Hz": "frequency", "steps/min": "frequency",
    "deg": "none", "%cycle": "none", "m/s": "speed", "1": "none",
}

_EXTREMUM_DEFINITIONS = {
    "hip_flexion": "maximum thigh flexion (late swing), thigh to the vertical",
    "hip_extension": "maximum thigh extension (minimum angle, late stance; negative = thigh behind the vertical)",
    "knee_stance_flexion": "knee peak flexion in stance (loading response)",
    "knee_stance_extension": "knee minimum flexion in mid/late stance, between the stance and swing flexion peaks",
    "knee_swing_flexion": "knee peak flexion in swing",
    "knee_swing_extension": "knee minimum flexion at the end of swing, around heel contact",
}

#: One-line definition of every parameter a coefficient file or `GaitModel.params` may hold.
DEFINITIONS: dict[str, str] = {
    "step_length_m": "distance from one foot's contact to the other foot's next contact",
    "step_frequency_steps_per_s": "steps per second (two steps per stride)",
    "hip_range_deg": (
        "hip-joint (thigh to pelvis) maximum flexion minus maximum extension over the cycle "
        "(Öberg 1994); not the thigh-to-vertical range"
    ),
    **{f"{name}_deg": text for name, text in _EXTREMUM_DEFINITIONS.items()},
    **{f"{name}_pct": f"% gait cycle (0 = heel contact) of the {text}" for name, text in _EXTREMUM_DEFINITIONS.items()},
    "shoulder_offset_deg": (
        "arm swing offset: shoulder (upper arm to the vertical, forward positive) = offset + gain x thigh "
        "of the opposite leg at (t - lag); the arm when that thigh is vertical"
    ),
    "shoulder_gain_ratio": (
        "arm swing gain: degrees of shoulder per degree of the opposite leg's thigh (see shoulder_offset_deg)"
    ),
    "shoulder_lag_pct": "arm swing lag behind the opposite leg's thigh, % gait cycle (see shoulder_offset_deg)",
    "thigh_range_deg": (
        "thigh-to-vertical maximum flexion minus maximum extension (the range the mannequin's hip moves)"
    ),
    "knee_stance_range_deg": "knee stance peak flexion minus the swing-end extension before it",
    "knee_swing_range_deg": "knee swing peak flexion minus the stance extension before it",
    "stride_length_m": "two step lengths",
    "stride_frequency_hz": "strides per second (half the step frequency)",
    "cadence_steps_per_min": "steps per minute (60 x step frequency)",
    "step_length_times_frequency_mps": "step length x step frequency (equals the speed in steady gait)",
}


@dataclass(frozen=True)
class Range:
    """A joint range derived from two extrema: ``peak - trough``, in degrees.

    Attributes
    ----------
    peak, trough : str
        Parameter names of the flexion extremum and the extension extremum before it.
    """

    peak: str
    trough: str


#: Ranges derived from the extrema. ``hip_range_deg`` is NOT among them: it is Table 1's
#: hip-joint range (thigh to pelvis, Öberg 1994), which the thigh-to-vertical extrema do not give.
RANGES: dict[str, Range] = {
    "thigh_range_deg": Range("hip_flexion_deg", "hip_extension_deg"),
    "knee_stance_range_deg": Range("knee_stance_flexion_deg", "knee_swing_extension_deg"),
    "knee_swing_range_deg": Range("knee_swing_flexion_deg", "knee_stance_extension_deg"),
}

#: Units of the quantities `derived_values` computes.
DERIVED_UNITS: dict[str, str] = {
    **{name: "deg" for name in RANGES},
    "stride_length_m": "m",
    "stride_frequency_hz": "Hz",
    "cadence_steps_per_min": "steps/min",
    "step_length_times_frequency_mps": "m/s",
}


def unit_of(name: str) -> str:
    """Unit of a parameter, from its name's suffix (``"m"``, ``"steps/s"``, ``"deg"``, ``"%cycle"``, ...).

    Parameters
    ----------
    name : str
        A parameter name such as ``knee_swing_flexion_pct``.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        The name does not end in a known unit suffix.
    """
    for suffix, unit in UNIT_BY_SUFFIX.items():
        if name.endswith(suffix):
            return unit
    raise ValueError(f"parameter name {name!r} does not end in a unit suffix ({', '.join(UNIT_BY_SUFFIX)})")


def scaling_of(name: str) -> str:
    """How a parameter scales with leg length: ``"length"``, ``"frequency"``, ``"none"`` or ``"speed"``."""
    return SCALING_BY_UNIT[unit_of(name)]


def definition(name: str) -> str:
    """One-line definition of a parameter (`DEFINITIONS`)."""
    return DEFINITIONS[name]


def check_name(name: str) -> None:
    """Raise `ValueError` unless ``name`` has a unit suffix and a definition."""
    unit_of(name)
    if name not in DEFINITIONS:
        raise ValueError(f"parameter {name!r} has no definition in gaitdata.parameters.DEFINITIONS")


def derived_values(values: dict) -> dict:
    """Quantities that follow from fitted ones by definition.

    Parameters
    ----------
    values : dict
        Parameter name -> float or ndarray (e.g. ``step_length_m``, ``hip_flexion_deg``).

    Returns
    -------
    dict
        Name -> value for every derived quantity whose inputs are present: the `RANGES`
        (``peak - trough``, deg), ``stride_length_m`` (2 x step length), ``stride_frequency_hz``
        (step frequency / 2), ``cadence_steps_per_min`` (60 x step frequency) and
        ``step_length_times_frequency_mps``.
    """
    out = {}
    for name, parts in RANGES.items():
        if parts.peak in values and parts.trough in values:
            out[name] = values[parts.peak] - values[parts.trough]
    if "step_length_m" in values and "step_frequency_steps_per_s" in values:
        step, frequency = values["step_length_m"], values["step_frequency_steps_per_s"]
        out["stride_length_m"] = 2.0 * step
        out["stride_frequency_hz"] = frequency / 2.0
        out["cadence_steps_per_min"] = frequency * 60.0
        out["step_length_times_frequency_mps"] = step * frequency
    return out


#: Where a value of each unit makes physical sense (gaitdata's stated bounds, not from a source):
#: every parameter of a physically checked model set over its whole domain when a file is loaded
#: (`gaitdata._structure`), and every extrapolated value (`physical_problems`). % cycle may pass
#: 100 a little where timing is unwrapped past heel contact.
PHYSICAL_RANGES = {"m": (0.0, 5.0), "steps/s": (0.0, 10.0), "deg": (-90.0, 180.0), "%cycle": (-50.0, 150.0),
                   "1": (-5.0, 5.0)}
#: In steady gait step length x step frequency is the speed; an extrapolated pair further from it
#: than this share of the speed is refused (the refit's own fits agree within 1.5 % over their
#: domains; gaitdata's bound).
STEP_PRODUCT_TOLERANCE = 0.03
#: (higher, lower, why): angles a joint's extrema keep in this order at every speed of walking and
#: running (a peak above the troughs beside it; the swing peak the knee's largest flexion).
ANGLE_ORDER = (
    ("hip_flexion_deg", "hip_extension_deg", "the thigh's flexion peak lies above its extension"),
    ("knee_stance_flexion_deg", "knee_stance_extension_deg", "the stance peak lies above the stance extension"),
    ("knee_stance_flexion_deg", "knee_swing_extension_deg", "the stance peak lies above the swing-end extension"),
    ("knee_swing_flexion_deg", "knee_stance_extension_deg", "the swing peak lies above the stance extension"),
    ("knee_swing_flexion_deg", "knee_swing_extension_deg", "the swing peak lies above the swing-end extension"),
    ("knee_swing_flexion_deg", "knee_stance_flexion_deg", "the swing peak is the knee's largest flexion"),
)
#: Joint -> the % cycle of its extrema in the order they come round the cycle (`JOINT_EXTREMA`).
TIMING_ORDER: dict[str, tuple[str, ...]] = {joint: tuple(f"{n}_pct" for n in names)
                                            for joint, names in JOINT_EXTREMA.items()}


def physical_problems(values: Mapping, speed_mps, *, ordered: bool = True) -> tuple[int, str] | None:
    """The first speed (index) at which the values break a physical relation, and which; None if none does.

    Relations: every value of a unit in `PHYSICAL_RANGES` inside its range; step length x step
    frequency within `STEP_PRODUCT_TOLERANCE` of the speed; and, with ``ordered``, the extrema's
    angles in `ANGLE_ORDER` and their timing in the order of `TIMING_ORDER` round the cycle (each
    after the one before, once round). Names a mapping lacks are not checked.

    Parameters
    ----------
    values : mapping
        Parameter name -> value(s) at the speeds (as `GaitModel.params` gives them).
    speed_mps : float or array_like
        The speeds, m/s.
    ordered : bool
        Check the orderings too (not for a model set whose equations break them inside their own
        domain, the published one: `gaitdata.document.PHYSICALLY_CHECKED_SETS`).

    Returns
    -------
    (int, str) or None
        Index of the first failing speed and what fails there ("gives step_length_m -0.106 m, ...").
    """
    speeds = np.atleast_1d(np.asarray(speed_mps, dtype=float))
    found: list[tuple[int, str]] = []

    def first(bad: np.ndarray, describe) -> None:
        bad = np.broadcast_to(bad, speeds.shape)
        if bad.any():
            k = int(np.argmax(bad))
            found.append((k, describe(k)))

    def at(name: str) -> np.ndarray:
        return np.broadcast_to(np.asarray(values[name], dtype=float), speeds.shape)

    for name in values:
        unit = next((u for suffix, u in UNIT_BY_SUFFIX.items() if name.endswith(suffix)), None)
        if unit in PHYSICAL_RANGES:
            lo, hi = PHYSICAL_RANGES[unit]
            v = at(name)
            first(~((v >= lo) & (v <= hi)), lambda k, n=name, v=v, u=unit, lo=lo, hi=hi:
                  f"gives {n} {v[k]:.4g} {u}, outside its physical range {lo:g}-{hi:g} {u}")
    if "step_length_m" in values and "step_frequency_steps_per_s" in values:
        product = at("step_length_m") * at("step_frequency_steps_per_s")
        first(~(np.abs(product - speeds) <= STEP_PRODUCT_TOLERANCE * speeds), lambda k: (
            f"gives step length x step frequency {product[k]:.4g} m/s for a speed of {speeds[k]:.4g} m/s "
            f"({100 * (product[k] / speeds[k] - 1):+.1f} %; steady gait has them equal within "
            f"{100 * STEP_PRODUCT_TOLERANCE:g} %)"))
    if ordered:
        for higher, lower, why in ANGLE_ORDER:
            if higher in values and lower in values:
                a, b = at(higher), at(lower)
                first(~(a > b), lambda k, h=higher, w=lower, a=a, b=b, y=why:
                      f"gives {h} {a[k]:.4g} deg, not above {w} {b[k]:.4g} deg ({y})")
        for joint, names in TIMING_ORDER.items():
            if all(n in values for n in names):
                pct = np.stack([at(n) for n in names])
                gaps = np.diff(np.concatenate([pct, pct[:1] + 100.0]), axis=0) % 100.0
                first(~((gaps > 0).all(axis=0) & (np.abs(gaps.sum(axis=0) - 100.0) < 1e-6)),
                      lambda k, j=joint, n=names, p=pct: (
                          f"puts the {j}'s extrema out of their order round the cycle ("
                          + ", ".join(f"{name} {p[i, k]:.3g}" for i, name in enumerate(n)) + ")"))
    return min(found, key=lambda problem: problem[0]) if found else None
