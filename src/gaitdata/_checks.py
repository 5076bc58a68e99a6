"""Number and choice checks shared by the library and the command line.

Every check raises `InputValueError` with a message that names the value (as plain Python shows
it: ``nan``, ``1.5``, never ``np.float64(nan)``) and what would be valid.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from .errors import InputValueError

__all__ = ["plain", "to_number", "check_positive", "check_in_range", "check_choice", "check_speeds", "unmasked"]


def plain(value) -> str:
    """A value as an error message shows it.

    Numbers as plain Python numbers (``nan``, ``1.5``, ``3``), arrays as lists of at most six of
    them, anything else as its ``repr`` (cut at 60 characters).
    """
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (np.timedelta64, np.datetime64)):  # numpy counts a time span as an integer
        return repr(value)
    if isinstance(value, int) and not -sys.float_info.max <= value <= sys.float_info.max:
        return f"an integer of {len(str(abs(value))) if abs(value) < 10 ** 4000 else 'over 4000'} digits"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, np.ma.MaskedArray) or value is np.ma.masked:
        return str(value) if np.size(value) <= 6 else str(value.ravel()[:6])[:-1] + " ...]"
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            return plain(value[()])
        flat = value.ravel()
        return "[" + ", ".join(plain(v) for v in flat[:6]) + (", ..." if flat.size > 6 else "") + "]"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def to_number(value, name: str, unit: str) -> float:
    """``float(value)`` for a real number or its text; refuse booleans, complex numbers and non-numbers.

    Parameters
    ----------
    value : object
        A number or a string such as ``"1.5"``.
    name, unit : str
        What the value is and its unit, for the message.

    Returns
    -------
    float
        Possibly NaN or infinite: the caller decides (see `check_positive`).
    """
    if isinstance(value, (bool, np.bool_, complex, np.complexfloating, np.timedelta64, np.datetime64)):
        raise InputValueError(f"{name} {plain(value)} is not a real number; give a value in {unit}")
    value = unmasked(value, name)
    if isinstance(value, str):
        text = value.strip()
        # float() takes "1_000" and "0_5"; a person typing a speed never means that.
        if "_" in text:
            raise InputValueError(f"{name} {value!r} is not a number; give a value in {unit}")
        value = text
    try:
        return float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputValueError(f"{name} {plain(value)} is not a number; give a value in {unit}") from None


def check_positive(value, name: str, unit: str, *, allow_zero: bool = False) -> float:
    """A finite number > 0 (or >= 0 with ``allow_zero``).

    Parameters
    ----------
    value : object
        Number or text.
    name, unit : str
        For the message (``"rate"``, ``"Hz"``).
    allow_zero : bool
        Whether 0 is valid.

    Returns
    -------
    float
    """
    number = to_number(value, name, unit)
    relation = ">= 0" if allow_zero else "> 0"
    if not math.isfinite(number):
        raise InputValueError(f"{name} {plain(number)} is not a finite number; give a value in {unit} {relation}")
    if number < 0 or (number == 0 and not allow_zero):
        problem = "negative" if allow_zero else "not positive"
        raise InputValueError(f"{name} {number:.6g} {unit} is {problem}; give a value in {unit} {relation}")
    return number


def check_in_range(value, name: str, unit: str, valid: tuple[float, float], *, what: str = "") -> float:
    """A finite number inside the closed interval ``valid``.

    Parameters
    ----------
    value : object
        Number or text.
    name, unit : str
        For the message.
    valid : (float, float)
        Lowest and highest valid value.
    what : str
        Why these bounds (e.g. ``"a plausible body size"``), for the message.

    Returns
    -------
    float
    """
    number = to_number(value, name, unit)
    lo, hi = valid
    if not math.isfinite(number) or not lo <= number <= hi:
        reason = f" is not {what}" if what else " is outside the valid range"
        raise InputValueError(f"{name} {plain(number) if not math.isfinite(number) else f'{number:.6g}'} "
                              f"{unit}{reason}; valid: {lo:.6g}-{hi:.6g} {unit}")
    return number


def check_choice(name: str, value, choices) -> str:
    """``value`` if it is one of ``choices``, else an error listing them."""
    if not isinstance(value, str) or value not in choices:
        raise InputValueError(f"{name} {plain(value)} is not known; choose one of {', '.join(choices)}")
    return value


def unmasked(value, name: str = "value"):
    """A masked array's data when nothing is masked; a masked value (or `numpy.ma.masked`) is refused.

    Taken as a plain array a masked entry would be whatever lies under the mask (a wrong number).
    Anything that is not a masked array is returned as it is.
    """
    if value is np.ma.masked:
        raise InputValueError(f"{name} is masked (numpy.ma.masked: a missing value); give a number")
    if isinstance(value, np.ma.MaskedArray):
        if np.ma.getmaskarray(value).any():
            raise InputValueError(f"{name} {plain(value)} has masked (missing) entries; give numbers only "
                                  "(e.g. array.compressed() or array.filled(...))")
        return np.asarray(value.data)
    return value


def check_speeds(speed_mps) -> np.ndarray | np.float64:
    """Speeds (m/s) as a float array of the input's shape after refusing what is not a positive real speed.

    Refused: NaN, infinite, zero or negative values; booleans, complex numbers, dates or time
    spans, strings that are not numbers, and arrays of more than one dimension.

    Parameters
    ----------
    speed_mps : float or array_like
        Speed(s), m/s.

    Returns
    -------
    ndarray or numpy.float64
        A numpy float for a plain scalar (the fast path), 0-d for another scalar, 1-d for a sequence.
    """
    scalar = _plain_scalar_speed(speed_mps)
    if scalar is not None:
        return scalar
    speed_mps = unmasked(speed_mps, "speed")
    try:
        raw = np.asarray(speed_mps) if not isinstance(speed_mps, np.ndarray) else speed_mps
    except (ValueError, TypeError, OverflowError):  # ragged nesting, objects numpy cannot hold
        raise InputValueError(f"speed {plain(speed_mps)} is not a number or a 1-d sequence of numbers; give "
                              "speeds in m/s greater than 0") from None
    if raw.dtype.kind in "bcmMUSOV" and not (raw.dtype.kind in "USO" and _all_numbers(raw)):
        raise InputValueError(
            f"speed {plain(speed_mps)} is not a real number (got {raw.dtype.name}); give a speed in m/s "
            "greater than 0"
        )
    if raw.ndim > 1:
        raise InputValueError(f"speeds must be a number or a 1-d sequence of numbers, not a {raw.ndim}-d array")
    try:
        speeds = raw.astype(float)
    except (TypeError, ValueError, OverflowError):
        raise InputValueError(f"speed {plain(speed_mps)} is not a number; give a speed in m/s greater than 0") from None
    flat = np.atleast_1d(speeds)
    if flat.size == 0:
        raise InputValueError("no speeds given; give a speed in m/s greater than 0")
    bad = ~np.isfinite(flat)
    if bad.any():
        raise InputValueError(f"speed {plain(flat[bad][0])} is not a finite number; give a speed in m/s greater than 0")
    nonpositive = flat <= 0
    if nonpositive.any():
        raise InputValueError(
            f"speed {flat[nonpositive][0]:.6g} m/s is not positive; walking and running models need "
            "a speed greater than 0 m/s (a standing mannequin is the trajectory planner's speed 0)"
        )
    return speeds


def _plain_scalar_speed(speed_mps) -> np.float64 | None:
    """The common case, a valid Python float or int, checked without numpy (None: check it the long way)."""
    if type(speed_mps) is float:
        return np.float64(speed_mps) if math.isfinite(speed_mps) and speed_mps > 0 else None
    if type(speed_mps) is int:
        if speed_mps > sys.float_info.max:
            raise InputValueError(f"speed {plain(speed_mps)} is too large for a number; give a speed in m/s "
                                  "greater than 0")
        return np.float64(speed_mps) if speed_mps > 0 else None
    return None


def _all_numbers(values: np.ndarray) -> bool:
    """Whether every element of a string or object array is a real number (or its text)."""
    for item in values.ravel():
        if isinstance(item, (bool, np.bool_, complex, np.complexfloating)):
            return False
        if isinstance(item, str) and "_" in item:
            return False
        try:
            float(item)
        except (TypeError, ValueError, OverflowError):
            return False
    return True
