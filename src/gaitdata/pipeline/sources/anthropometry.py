"""Leg length for Hof (1996) scaling: the one landmark, and the adult and child rules from height.

Hof's dimensionless numbers (speed / sqrt(g L), cadence * sqrt(L / g), step length / L) need a
leg length L, and which length is taken changes every dimensionless number (and whether two data
sets lie on one curve). gaitdata uses ONE landmark for every scaling (`LEG_LANDMARK`): the
standing height of the greater trochanter, as Snyder et al. 1977 measured it on 4127 US children
and youths aged 2-19 (``data/raw/snyder1977``). Rules from height, both DERIVED:

- children (`child_leg_length_to_height_ratio`): trochanteric height / stature of Snyder's age
  groups, interpolated in stature (0.476 at 108 cm);
- adults (`leg_length_to_height_ratio`): the same survey's oldest group, 17.5-19 y (0.507), so the
  child rule meets the adult one at adulthood (at that group's 170.9 cm, held above).

A data set's own measured leg length would be used where it is this landmark; the one measured
leg length in the data, Schreiber & Moissenet 2019's (another landmark, protocol not read;
0.466 +- 0.016 x height, `measured_leg_ratio`), was tried on the landmark (each walker's measured
proportion kept) and predicts the walkers' own held-out steps worse than their heights do
(`benchmarks/validation.py`, leave one subject out: step length RMS error 0.041 against 0.030 m,
cadence 0.145 against 0.094 steps/s): every adult's L is the adult rule x height. Schwartz 2008
published its children's numbers already dimensionless with its own leg length, whose landmark
was not read: it is taken to be this landmark (`LEG_LANDMARK_ASSUMPTION`; with it Schwartz's
children lie on the adults' step curves, and their own angles imply their measured step length,
which the other landmarks do not give: the sensitivity block of the coefficient JSON shows both).
The other landmarks in reach are kept for that sensitivity (`landmark_alternatives`): the walkers'
measured leg length and Winter's standing hip height 0.530 H (read from PyExPhys, which cites
Winter's *Biomechanics and Motor Control of Human Movement* (2009), Figure 4.1, after Drillis &
Contini 1966; ``data/raw/anthropometry/``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pandas as pd

from ...errors import InputValueError
from . import schreiber2019, snyder1977
from ._common import read_raw_csv

__all__ = [
    "CITATION", "TRANSCRIPTION", "SOURCE_ID", "LEG_LENGTH_SEGMENT", "LegLengthRatio", "segment_length_ratios",
    "leg_length_to_height_ratio", "leg_length_from_height", "CHILD_AGE_RANGE_YEARS", "CHILD_RATIO_DERIVATION",
    "child_ratio_table", "child_leg_length_to_height_ratio", "LEG_LANDMARK", "LEG_LANDMARK_ASSUMPTION",
    "ADULT_RATIO_DERIVATION", "hip_height_ratio", "measured_leg_ratio",
    "landmark_alternatives",
]

RAW_FILE = "anthropometry/segment_length_ratios.csv"

CITATION = (
    "Winter DA (2009). Biomechanics and Motor Control of Human Movement. New York, N.Y.: Wiley "
    "(Figure 4.1, segment lengths as fractions of body height, after Drillis R, Contini R "
    "(1966), Body Segment Parameters, Technical Report 1166.03, School of Engineering and "
    "Science, New York University; that report was not read)."
)

TRANSCRIPTION = (
    "GitHub dpfens/PyExPhys, pyexphys/anthropometry.py, commit "
    "89d19374d31d44a59e86e253731ea0d48ea25666: class Segment, methods height_hips "
    "('return 0.530 * self.body_height'), height_knee (0.285), height_ankle (0.039); module "
    "docstring cites Winter 2009. Winter's figure itself was not read."
)

SOURCE_ID = "anthropometry"

#: The segment of ``segment_length_ratios.csv`` that is Winter's standing hip height (`hip_height_ratio`).
LEG_LENGTH_SEGMENT = "hip_height"

#: The one leg-length landmark of every scaling in gaitdata.
LEG_LANDMARK = "trochanteric height: the standing height of the greater trochanter above the floor (Snyder et al. 1977)"
#: What the children's data assume about that landmark.
LEG_LANDMARK_ASSUMPTION = ("Schwartz 2008's dimensionless numbers use its own leg length, whose landmark was not "
                           "read; it is taken to be trochanteric height (an assumption; the sensitivity block shows "
                           "the other landmarks)")
#: How the adult rule is had.
ADULT_RATIO_DERIVATION = ("DERIVED: trochanteric height / stature of Snyder et al. 1977's oldest group, 17.5-19 y, "
                          "sexes together (a ratio of group means, data/raw/snyder1977), where the children's rule "
                          "ends")


class LegLengthRatio(NamedTuple):
    """Leg length / body height with where it comes from (unpacks as ``ratio, provenance``)."""

    ratio: float
    provenance: dict


def segment_length_ratios() -> pd.DataFrame:
    """Standing segment heights as fractions of body height.

    Returns
    -------
    pandas.DataFrame
        3 rows (``hip_height``, ``knee_height``, ``ankle_height``), columns:

        - ``segment``: name.
        - ``ratio_to_height``: height above the ground / body height, dimensionless (as read).
        - ``definition``: the docstring line of the source method, quoted.
        - ``quoted_code``: the source line that states the number, quoted.
        - ``original_source``: the work the transcription cites.
    """
    raw = read_raw_csv(RAW_FILE, dtype={"segment": "string"})
    out = raw[["segment", "ratio_to_height", "definition", "quoted_code", "original_source"]]
    out = out.copy()
    out["ratio_to_height"] = out["ratio_to_height"].astype(float)
    out.attrs.update(citation=CITATION, transcription=TRANSCRIPTION, raw_file=RAW_FILE)
    return out


def hip_height_ratio() -> LegLengthRatio:
    """Winter's standing hip height / body height, 0.530 (a landmark kept for the sensitivity, not the rule).

    Returns
    -------
    LegLengthRatio
        ``ratio`` (float, dimensionless: L / H) and ``provenance`` (dict with ``segment``,
        ``definition``, ``quoted_code``, ``read_from``, ``original_source``, ``raw_file``).
    """
    table = segment_length_ratios()
    row = table.loc[table["segment"] == LEG_LENGTH_SEGMENT]
    if len(row) != 1:
        raise InputValueError(f"{RAW_FILE}: expected one {LEG_LENGTH_SEGMENT!r} row")
    row = row.iloc[0]
    provenance = {
        "segment": LEG_LENGTH_SEGMENT,
        "definition": str(row["definition"]),
        "quoted_code": str(row["quoted_code"]),
        "read_from": TRANSCRIPTION,
        "original_source": CITATION,
        "raw_file": RAW_FILE,
    }
    return LegLengthRatio(float(row["ratio_to_height"]), provenance)


def _oldest_group():
    snyder = snyder1977.leg_proportions()
    return snyder[snyder["sex"] == "all"].sort_values("age_years_mid").iloc[-1]


def leg_length_to_height_ratio() -> LegLengthRatio:
    """The adult rule: trochanteric height / height of Snyder 1977's 17.5-19 y group (DERIVED; `LEG_LANDMARK`).

    Returns
    -------
    LegLengthRatio
        ``ratio`` (0.507) and ``provenance`` (``segment`` ``"trochanteric_height"``, ``landmark``,
        ``derivation``, ``read_from``, ``original_source``, ``raw_file``).
    """
    oldest = _oldest_group()
    provenance = {
        "segment": "trochanteric_height",
        "landmark": LEG_LANDMARK,
        "derivation": (f"{ADULT_RATIO_DERIVATION}: {oldest['trochanteric_height_cm']:g} cm / "
                       f"{oldest['stature_cm']:g} cm"),
        "read_from": snyder1977.READ_FROM,
        "original_source": snyder1977.CITATION,
        "raw_file": snyder1977.RAW_FILE,
    }
    return LegLengthRatio(float(oldest["trochanteric_height_to_stature_ratio"]), provenance)


def measured_leg_ratio() -> LegLengthRatio:
    """The Schreiber 2019 walkers' mean measured leg length / height (their own landmark; DERIVED).

    Computed from the subjects the loader gives (a subject held out of a validation is left out).
    """
    subjects = schreiber2019.subjects()
    ratios = subjects["leg_length_m"].to_numpy(float) / subjects["height_m"].to_numpy(float)
    provenance = {
        "segment": "measured_leg_length",
        "derivation": (f"DERIVED: mean over the {ratios.size} Schreiber 2019 walkers of measured leg length / "
                       f"measured height (SD {np.std(ratios, ddof=1):.3f}); the data set's own measure, protocol "
                       "not read"),
        "sd": float(np.std(ratios, ddof=1)),
        "n": int(ratios.size),
        "read_from": schreiber2019.READ_FROM,
        "original_source": schreiber2019.CITATION,
    }
    return LegLengthRatio(float(np.mean(ratios)), provenance)


def leg_length_from_height(height_m: float, ratio: float | None = None) -> float:
    """Leg length in m from body height in m (DERIVED: ``ratio * height_m``).

    Parameters
    ----------
    height_m
        Body height, m; finite and > 0.
    ratio
        Leg length / body height; default `leg_length_to_height_ratio` (the adult rule of
        `LEG_LANDMARK`). Pass another value to state a different leg-length assumption (e.g. for
        a child).

    Returns
    -------
    float
        Leg length, m.
    """
    for name, value in (("height_m", height_m), ("ratio", ratio)):
        if value is None:
            continue
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InputValueError(f"{name} must be a number, got {value!r}") from None
        if not math.isfinite(number) or number <= 0:
            raise InputValueError(f"{name} must be finite and > 0, got {value!r}")
    used = leg_length_to_height_ratio().ratio if ratio is None else float(ratio)
    if used >= 1:
        raise InputValueError(f"ratio must be < 1 (leg shorter than body), got {ratio!r}")
    return used * float(height_m)


#: Ages (years, group midpoints) of Snyder 1977 used for the children's rule: every group, 2.0-3.5 to
#: 17.5-19 y, so that the rule reaches adulthood (the mannequin children, 108-115 cm, are about 5-6 y).
CHILD_AGE_RANGE_YEARS = (2.0, 19.0)

CHILD_RATIO_DERIVATION = (
    "DERIVED: trochanteric height / stature of Snyder et al. 1977 (group means, sexes together, age groups 2.0-3.5 "
    "to 17.5-19 y, read from a secondary copy: data/raw/snyder1977), interpolated linearly in stature and held "
    "beyond the ends: at and above the oldest group's stature it is the adult rule, so the two rules meet at "
    "adulthood; a ratio of group means. " + LEG_LANDMARK_ASSUMPTION
)


def child_ratio_table() -> pd.DataFrame:
    """Snyder 1977 stature and the children's rule by stature (DERIVED ratios).

    Returns
    -------
    pandas.DataFrame
        ``age_years_mid``, ``stature_cm``, ``trochanteric_height_cm``, ``trochanteric_ratio``
        (trochanteric height / stature, derived) and ``ratio`` (the children's rule,
        `CHILD_RATIO_DERIVATION`: the same), sorted by stature, sexes together, ages in
        `CHILD_AGE_RANGE_YEARS`. ``attrs``: ``derivation``, ``adult_ratio``.
    """
    table = snyder1977.leg_proportions()
    lo, hi = CHILD_AGE_RANGE_YEARS
    rows = table[(table["sex"] == "all") & (table["age_years_mid"] >= lo) & (table["age_years_mid"] <= hi)]
    out = rows[["age_years_mid", "stature_cm", "trochanteric_height_cm"]].copy()
    out["trochanteric_ratio"] = rows["trochanteric_height_to_stature_ratio"].to_numpy(float)
    out["ratio"] = out["trochanteric_ratio"]  # the landmark itself: the rule IS the measured proportion
    out = out.sort_values("stature_cm").reset_index(drop=True)
    out.attrs["derivation"] = CHILD_RATIO_DERIVATION
    out.attrs["adult_ratio"] = leg_length_to_height_ratio().ratio
    return out


def child_leg_length_to_height_ratio(height_m: float) -> LegLengthRatio:
    """A child's leg length / height at a stature (`CHILD_RATIO_DERIVATION`).

    Parameters
    ----------
    height_m : float
        Stature, m; outside the table's statures the end group's ratio is used (and said): at
        and above the oldest group's stature, the adult rule.

    Returns
    -------
    LegLengthRatio
        ``ratio`` and ``provenance`` (``segment`` "trochanteric_height", ``landmark``,
        ``read_from``, ``original_source``, ``derivation``, ``clamped``, ``raw_file``).
    """
    table = child_ratio_table()
    stature_cm = 100.0 * float(height_m)
    statures = table["stature_cm"].to_numpy(float)
    ratio = float(np.interp(stature_cm, statures, table["ratio"].to_numpy(float)))
    provenance = {
        "segment": "trochanteric_height",
        "landmark": LEG_LANDMARK,
        "read_from": snyder1977.READ_FROM,
        "original_source": snyder1977.CITATION,
        "derivation": CHILD_RATIO_DERIVATION,
        "clamped": bool(stature_cm < statures[0] or stature_cm > statures[-1]),
        "raw_file": snyder1977.RAW_FILE,
    }
    return LegLengthRatio(ratio, provenance)


def landmark_alternatives() -> dict[str, tuple[float, str]]:
    """Adult leg length / height of every landmark in reach: name -> (ratio, what it is).

    ``trochanteric_height`` is the rule (`leg_length_to_height_ratio`); the others are kept for
    the scaling's sensitivity to the landmark: the Schreiber walkers' measured leg length (their
    mean ratio, derived) and Winter's standing hip height (read).
    """
    return {
        "trochanteric_height": (leg_length_to_height_ratio().ratio, "the rule: " + ADULT_RATIO_DERIVATION),
        "measured_leg_length": (measured_leg_ratio().ratio, measured_leg_ratio().provenance["derivation"]),
        "hip_height": (hip_height_ratio().ratio, "Winter 2009 standing hip height (PyExPhys), 0.530 x height"),
    }
