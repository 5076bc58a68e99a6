"""Snyder et al. 1977: children's stature, sitting height and trochanteric height by age group.

One raw file, ``data/raw/snyder1977/group_means.csv``: group means (cm) of stature, erect sitting
height and trochanteric height for age groups 2.0-3.5 y to 17.5-19.0 y (16 groups), sexes together
and boys and girls separately, copied as printed from a SECONDARY copy (the JSON file
``src/hifipushie/growth.json`` of GitHub joeleaver/hifipushie, which compiled them from the NIST
AnthroKids web tables of the report). Only one spot check of that copy against another
transcription was made (data card ``data/raw/snyder1977/README.md``).

`leg_proportions` derives the two leg-to-stature ratios a child's leg length can be taken from;
ratios of group means, not means of individual ratios. No value here says how Schwartz et al.
2008 measured leg length: that is still a gap (see the data card).
"""

from __future__ import annotations

import pandas as pd

from ...errors import RawDataIntegrityError
from ._common import read_raw_csv, verified_sha256

__all__ = [
    "CITATION",
    "DERIVED_COLUMNS",
    "MEASURES",
    "READ_FROM",
    "SOURCE_ID",
    "group_means",
    "leg_proportions",
]

RAW_FILE = "snyder1977/group_means.csv"
SOURCE_ID = "snyder1977"

CITATION = (
    "Snyder RG, Schneider LW, Owings CL, Reynolds HM, Golomb DH, Schork MA (1977). Anthropometry "
    "of Infants, Children, and Youths to Age 18 for Product Safety Design. Final report "
    "UM-HSRI-77-17, Highway Safety Research Institute, The University of Michigan, for the "
    "Consumer Product Safety Commission (contract CPSC-C-75-0068). Tables as published by NIST "
    "AnthroKids (https://math.nist.gov/~SRessler/anthrokids/; not read here)."
)

READ_FROM = (
    "GitHub joeleaver/hifipushie, src/hifipushie/growth.json, commit "
    "0f967b621e68bf043079b5bceebd05c6aea192e0, keys snyder_children.{stature, sitting_height, "
    "trochanteric_height}.{all, m, f} (a secondary copy compiled by that repository's "
    "spikes/humans/make_growth.py from the NIST AnthroKids tables; one spot check only)."
)

#: The three measures of the raw file (its ``measure`` column), as named by the copy.
MEASURES = ("stature", "sitting_height", "trochanteric_height")

#: The copy's sex keys -> the loader's codes (M / F as the other sources; ``all`` = both sexes).
SEX_CODES = {"all": "all", "m": "M", "f": "F"}

#: Columns of `leg_proportions` that the library computes, and how.
DERIVED_COLUMNS = {
    "subischial_leg_length_cm": "derived: stature_cm - sitting_height_cm (group means)",
    "trochanteric_height_to_stature_ratio": (
        "derived: trochanteric_height_cm / stature_cm (ratio of group means)"
    ),
    "subischial_leg_length_to_stature_ratio": (
        "derived: (stature_cm - sitting_height_cm) / stature_cm (ratio of group means)"
    ),
}


def group_means() -> pd.DataFrame:
    """The raw file as read: one row per measure x sex x age group.

    Returns
    -------
    pandas.DataFrame
        144 rows (3 measures x 3 sex keys x 16 age groups), columns:

        - ``measure``: ``"stature"``, ``"sitting_height"`` or ``"trochanteric_height"``.
        - ``sex``: ``"all"`` (both sexes together), ``"M"`` (boys) or ``"F"`` (girls); the copy
          writes ``all``, ``m``, ``f``.
        - ``age_years_mid``: the copy's midpoint of the age group, years (2.75 = 2.0-3.5 y,
          4.0, 5.0, ..., 17.0, 18.25 = 17.5-19.0 y).
        - ``mean_cm``: the group mean, cm, as printed.

    Raises
    ------
    RawDataIntegrityError
        If the file holds another measure or sex key than the ones above.
    """
    raw = read_raw_csv(RAW_FILE, dtype={"measure": "string", "sex": "string"})
    for column, allowed in (("measure", MEASURES), ("sex", tuple(SEX_CODES))):
        unknown = sorted(set(raw[column]) - set(allowed))
        if unknown:
            raise RawDataIntegrityError(
                f"{RAW_FILE}: {column} {unknown} not among {list(allowed)}"
            )
    out = raw.assign(sex=raw["sex"].map(SEX_CODES).astype("string"))
    out = out.astype({"age_years_mid": float, "mean_cm": float})
    out.attrs.update(
        citation=CITATION, read_from=READ_FROM, raw_file=RAW_FILE, derived_columns={}
    )
    return out


def leg_proportions() -> pd.DataFrame:
    """Per sex and age group: the three measures and the DERIVED leg-to-stature ratios.

    Returns
    -------
    pandas.DataFrame
        48 rows (3 sex codes x 16 age groups), sorted by sex and age, columns:

        - ``sex``: ``"all"``, ``"M"`` or ``"F"``. ``age_years_mid``: years (see `group_means`).
        - ``stature_cm``, ``sitting_height_cm``, ``trochanteric_height_cm``: group means, cm, as
          read. The report's own landmark definitions were not read; trochanteric height is, by
          its name, the height of the greater trochanter (a bony landmark, not the hip joint
          centre) above the floor.
        - ``subischial_leg_length_cm``: DERIVED, stature - sitting height, cm.
        - ``trochanteric_height_to_stature_ratio``: DERIVED, dimensionless.
        - ``subischial_leg_length_to_stature_ratio``: DERIVED, dimensionless.
        - ``source``: ``"snyder1977"``.

        Ratios of group means, not means of individual ratios. ``DataFrame.attrs
        ["derived_columns"]`` says how each derived column was computed.

    Raises
    ------
    RawDataIntegrityError
        If a measure is missing for some sex x age group, or given twice.
    """
    # Asked for dozens of times per document build (the adult leg rule): derived once per verified file.
    digest = verified_sha256(RAW_FILE)
    if digest not in _PROPORTIONS:
        _PROPORTIONS[digest] = _leg_proportions(group_means())
    return _PROPORTIONS[digest].copy(deep=True)


#: `leg_proportions` by the sha256 of `RAW_FILE` (checked against the manifest at every call).
_PROPORTIONS: dict[str, pd.DataFrame] = {}


def _leg_proportions(long: pd.DataFrame) -> pd.DataFrame:
    """`leg_proportions` of the table `group_means` read."""
    keys = ["sex", "age_years_mid"]
    if long.duplicated(["measure", *keys]).any():
        raise RawDataIntegrityError(
            f"{RAW_FILE}: a measure is given twice for one sex x age"
        )
    wide = long.pivot(index=keys, columns="measure", values="mean_cm")
    if wide.isna().any().any() or list(wide.columns.sort_values()) != sorted(MEASURES):
        raise RawDataIntegrityError(
            f"{RAW_FILE}: every sex x age needs all of {list(MEASURES)}"
        )
    wide = wide.rename(columns={measure: f"{measure}_cm" for measure in MEASURES})
    out = wide.reset_index()[keys + [f"{measure}_cm" for measure in MEASURES]]
    out.columns.name = None
    out["subischial_leg_length_cm"] = out["stature_cm"] - out["sitting_height_cm"]
    out["trochanteric_height_to_stature_ratio"] = (
        out["trochanteric_height_cm"] / out["stature_cm"]
    )
    out["subischial_leg_length_to_stature_ratio"] = (
        out["subischial_leg_length_cm"] / out["stature_cm"]
    )
    out["source"] = SOURCE_ID
    out["sex"] = out["sex"].astype("string")
    out.attrs.update(
        citation=CITATION,
        read_from=READ_FROM,
        raw_file=RAW_FILE,
        derived_columns=dict(DERIVED_COLUMNS),
    )
    return out
