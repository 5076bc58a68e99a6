"""The reference bodies of the refit set: the paper's 169 cm adult and 108 cm child.

Kept apart from the walking and running refits, which both build on it.
"""

from __future__ import annotations

from ..sources import anthropometry
from . import published

__all__ = ["CHILD_REFERENCE_HEIGHT_M", "adult_reference_leg_length_m", "adult_leg_length_m",
           "child_reference_leg_length_m", "leg_ratio_entry"]

#: The paper's representative six-year-old child, "average 108 cm tall" (Section 3.3).
CHILD_REFERENCE_HEIGHT_M = 1.08


def adult_reference_leg_length_m() -> dict:
    """The adult reference body: the paper's 169 cm and the adult rule (`anthropometry.leg_length_to_height_ratio`).

    Returns
    -------
    dict
        ``height_m``, ``ratio`` (leg length / height), ``leg_length_m`` and ``source`` (text).
    """
    ratio, provenance = anthropometry.leg_length_to_height_ratio()
    height = published.REFERENCE_HEIGHT_M
    return {
        "height_m": height,
        "ratio": ratio,
        "leg_length_m": height * ratio,
        "source": (
            f"height {height} m as assumed by Yi et al. 2013 (Section 3.1); leg length = "
            f"{ratio:.4f} x height (the adult rule: {provenance['derivation']}; landmark: {provenance['landmark']})"
        ),
    }


def adult_leg_length_m() -> float:
    """The adult reference leg length, m: 1.69 m x the adult rule (`adult_reference_leg_length_m`)."""
    return float(adult_reference_leg_length_m()["leg_length_m"])


def child_reference_leg_length_m() -> dict:
    """The child reference body: the paper's 108 cm and the children's rule (derived; it meets the adult one).

    Returns
    -------
    dict
        ``height_m``, ``ratio``, ``leg_length_m``, ``source`` (text) and ``provenance``.
    """
    ratio, provenance = anthropometry.child_leg_length_to_height_ratio(CHILD_REFERENCE_HEIGHT_M)
    return {
        "height_m": CHILD_REFERENCE_HEIGHT_M,
        "ratio": ratio,
        "leg_length_m": CHILD_REFERENCE_HEIGHT_M * ratio,
        "provenance": provenance,
        "source": (
            f"height {CHILD_REFERENCE_HEIGHT_M} m, the paper's representative 6-year-old (Section 3.3); leg "
            f"length = {ratio:.4f} x height, the children's rule at that stature "
            f"({provenance['derivation']}); pass leg_length_m for a measured mannequin"
        ),
    }


def leg_ratio_entry(population: str) -> dict:
    """A gait block's ``leg_length_to_height_ratio``: ``{"ratio", "source"}`` (and, for children, the table).

    The runtime should take a body's leg length from this ratio of its own population block (the
    model set's top-level ratio is the adult one).
    """
    if population == "adult":
        ratio, provenance = anthropometry.leg_length_to_height_ratio()
        return {"ratio": ratio, "landmark": provenance["landmark"],
                "source": f"{provenance['derivation']}; read from {provenance['read_from']}"}
    reference = child_reference_leg_length_m()
    table = anthropometry.child_ratio_table()
    return {
        "ratio": reference["ratio"],
        "landmark": reference["provenance"]["landmark"],
        "source": reference["provenance"]["derivation"],
        "at_height_m": CHILD_REFERENCE_HEIGHT_M,
        "by_stature_cm": [[float(h), float(r)] for h, r in zip(table["stature_cm"], table["ratio"])],
    }
