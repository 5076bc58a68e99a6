"""Speed profiles: a speed against time (`SpeedProfile`), read from CSV and checked.

(`gaitdata.trajectory.scurves` makes smooth starts and stops.)

Interpolation rule (what makes a profile's corners harmless). Between two rows the speed follows
the monotone cubic through the rows (`gaitdata.trajectory.hermite.monotone_slopes`: zero slope at
the first and last row, where the profile is held, and at every row where the speed turns or
stays), not a straight line. So the speed keeps the rows' values, never leaves the range of two
neighbouring rows (no overshoot, never below 0), and has a continuous acceleration: a joint's
angular velocity, which depends on the acceleration, has no step at any corner, and its angular
acceleration, which depends on the jerk, stays bounded. A profile whose acceleration anywhere
exceeds `MAX_ACCEL_MPS2` (a step, say 0 -> 2 m/s within a microsecond) is refused, naming the rows:
no person walks or runs like that, and the legs would have to jump.
"""

from __future__ import annotations

import array
import csv
import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .._checks import plain, unmasked
from ..errors import InputValueError
from ..parameters import KMH_PER_MPS
from .hermite import (
    cubic_coefficients,
    hermite_derivatives,
    hermite_integral,
    hermite_value_in_interval,
    monotone_slopes,
)
from .output import Table

__all__ = ["MAX_ACCEL_MPS2", "MAX_PROFILE_ROWS", "MAX_PROFILE_BYTES", "SpeedProfile", "read_speed_profile",
           "as_speed_profile", "check_profile"]

#: Largest speed-profile acceleration accepted, m/s^2 (about 1 g): gaitdata's bound, chosen well above
#: what a walking or running person does (a sprint start stays below it), so that only a step or a
#: typing error in a profile is refused.
MAX_ACCEL_MPS2 = 10.0
#: Most rows a speed-profile file may have (a day at 10 Hz, almost 3 h at 100 Hz): what is read
#: stays small (8 bytes a number), and planning a profile costs memory in its number of rows.
MAX_PROFILE_ROWS = 1_000_000
#: Largest speed-profile file read, bytes (a million rows of ``time_s,speed_mps`` with comments).
MAX_PROFILE_BYTES = 64 * 1024 * 1024
#: The columns a profile file may give.
_COLUMNS = ("time_s", "speed_mps", "speed_kmh")
#: Cells a CSV reader takes for a missing value (pandas' defaults): reported as ``nan``.
_MISSING = frozenset({"", "#N/A", "#N/A N/A", "#NA", "-1.#IND", "-1.#QNAN", "-NaN", "-nan", "1.#IND",
                      "1.#QNAN", "<NA>", "N/A", "NA", "NULL", "NaN", "None", "n/a", "nan", "null"})
#: speed_mps and speed_kmh / 3.6 given together must agree to this (relative, or 1e-6 m/s).
_UNIT_AGREEMENT = 1e-3


class SpeedProfile(Table):
    """A speed against time: the monotone C1 cubic through the rows, the first speed before them, the last after.

    Parameters
    ----------
    time_s : array_like
        Times, s, finite and strictly increasing.
    speed_mps : array_like
        Speeds, m/s, finite and >= 0, one per time.
    acceleration_mps2 : array_like, optional
        Acceleration at each row, m/s^2 (default: the monotone rule of the module docstring).

    Notes
    -----
    Build one with `as_speed_profile` (which checks the rows); the constructor does not check.
    ``profile["time_s"]``, ``profile.columns``, ``len(profile)`` and ``to_frame()`` work as for
    every `Table`.
    """

    def __init__(self, time_s, speed_mps, acceleration_mps2=None):
        super().__init__({"time_s": np.asarray(time_s, dtype=float),
                          "speed_mps": np.asarray(speed_mps, dtype=float)})
        #: Whether the row accelerations are the monotone rule's (so the speed stays between two rows).
        self.monotone = acceleration_mps2 is None
        if acceleration_mps2 is None:
            acceleration_mps2 = monotone_slopes(self.time_s, self.speed_mps)
        self.acceleration_mps2 = np.asarray(acceleration_mps2, dtype=float)
        self._coefficients = None
        self._row_ranges = None

    @property
    def time_s(self) -> np.ndarray:
        """Times of the rows, s."""
        return self["time_s"]

    @property
    def speed_mps(self) -> np.ndarray:
        """Speeds of the rows, m/s."""
        return self["speed_mps"]

    def speed_at(self, time_s) -> np.ndarray:
        """Speed at the given times (s), m/s: the cubic between rows, held beyond the ends; never below 0.

        With the monotone rule the speed never leaves the range of the two rows around it; the
        value is clipped to that range (and to >= 0), so that rounding cannot take it out (at
        1e-300 m/s, or 1e16 m/s, the cubic's last bit could).
        """
        if self._coefficients is None and len(self) > 1:
            v = self.speed_mps
            self._coefficients = cubic_coefficients(v, self.acceleration_mps2, np.diff(self.time_s))
            self._row_ranges = np.minimum(v[:-1], v[1:]), np.maximum(v[:-1], v[1:])
        value, row = hermite_value_in_interval(self.time_s, self.speed_mps, self.acceleration_mps2, time_s,
                                               self._coefficients)
        value = np.asarray(value)   # fresh (made by the look-up), so the steps below may work in place
        if self.monotone and row is not None:
            row = np.asarray(row)
            # the rows around each time (the last row at or before it, as `numpy.searchsorted`): the
            # interval the cubic was evaluated in, or the one before where a time just below a row
            # rounded onto it
            times = np.asarray(time_s, dtype=float)
            row -= times < self.time_s.take(row)
            np.maximum(row, 0, out=row)
            lo, hi = self._row_ranges
            # `numpy.clip` is maximum then minimum: the same two operations, in place
            np.maximum(value, lo.take(row), out=value)
            np.minimum(value, hi.take(row), out=value)
        np.maximum(value, 0.0, out=value)
        value += 0.0  # never -0.0
        return value if value.ndim else value[()]

    def acceleration_at(self, time_s) -> np.ndarray:
        """Acceleration at the given times (s), m/s^2 (0 beyond the ends)."""
        return hermite_derivatives(self.time_s, self.speed_mps, self.acceleration_mps2, time_s)[0]

    def jerk_at(self, time_s) -> np.ndarray:
        """Jerk at the given times (s), m/s^3 (0 beyond the ends; steps at the rows)."""
        return hermite_derivatives(self.time_s, self.speed_mps, self.acceleration_mps2, time_s)[1]

    def distance_at(self, time_s) -> np.ndarray:
        """Distance travelled from ``time_s[0]`` to the given times, m (negative before it)."""
        return hermite_integral(self.time_s, self.speed_mps, self.acceleration_mps2, time_s)

    def segment_ranges(self) -> tuple[np.ndarray, np.ndarray]:
        """Lowest and highest speed (m/s) of each piece between two rows.

        The rows' own, unless a row's acceleration was given so that the cubic overshoots them.
        """
        v = self.speed_mps
        lo, hi = np.minimum(v[:-1], v[1:]), np.maximum(v[:-1], v[1:])
        if len(self) < 2:
            return lo, hi
        c1, c2, c3 = cubic_coefficients(v, self.acceleration_mps2, np.diff(self.time_s))
        # turning points: c1 + 2 c2 s + 3 c3 s^2 = 0 inside (0, 1)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            root = np.sqrt(np.maximum(c2 * c2 - 3.0 * c1 * c3, 0.0))
            candidates = [np.where(c3 != 0, (-c2 + sign * root) / (3.0 * c3), -c1 / (2.0 * c2)) for sign in (1, -1)]
        for s in candidates:
            inside = np.isfinite(s) & (s > 0) & (s < 1)
            s = np.where(inside, s, 0.0)
            value = np.where(inside, v[:-1] + s * (c1 + s * (c2 + s * c3)), lo)
            lo, hi = np.minimum(lo, value), np.maximum(hi, np.where(inside, value, hi))
        return lo, hi

    def peak_acceleration(self) -> tuple[float, int]:
        """Largest ``|acceleration|`` (m/s^2) and the row that starts the interval where it is."""
        if len(self) < 2:
            return 0.0, 0
        h = np.diff(self.time_s)
        c1, c2, c3 = cubic_coefficients(self.speed_mps, self.acceleration_mps2, h)
        # a(s) h = c1 + 2 c2 s + 3 c3 s^2: largest at s = 0, 1 or its vertex s = -c2 / (3 c3)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            vertex = np.clip(np.where(c3 != 0, -c2 / (3.0 * c3), 0.0), 0.0, 1.0)
            candidates = [np.abs(c1 + 2 * c2 * s + 3 * c3 * s * s) / h for s in (0.0, 1.0, vertex)]
        peak = np.max(candidates, axis=0)
        unknown = ~np.isfinite(peak)  # an overflowing interval (NaN or inf) is the worst of all
        row = int(np.argmax(unknown)) if unknown.any() else int(np.argmax(peak))
        return float(peak[row]), row


def read_speed_profile(path) -> SpeedProfile:
    """Read a speed profile CSV: columns ``time_s`` and ``speed_mps`` (or ``speed_kmh``).

    ``#`` starts a comment (to the end of the line); blank lines are skipped; spaces around
    names and values are ignored; other columns are ignored, but a column named twice is refused,
    and ``speed_mps`` and ``speed_kmh`` given together must agree in every row. Times must be
    finite and strictly increasing; speeds finite and >= 0. Between rows the speed follows the
    monotone cubic of the module docstring; before the first row it is the first speed, after
    the last the last. The file is read line by line into arrays (about 24 bytes a row), and at
    most `MAX_PROFILE_ROWS` rows and `MAX_PROFILE_BYTES` bytes are read.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    SpeedProfile
        ``time_s`` (s) and ``speed_mps`` (m/s; ``speed_kmh`` / 3.6).

    Raises
    ------
    InputValueError
        Missing or unreadable file, a directory, too large, missing or duplicated column,
        non-numbers, NaN, negative speeds, times not increasing, speeds in two units that disagree,
        an acceleration above `MAX_ACCEL_MPS2`: the message names the file, the row and the value.
    """
    path = Path(path)
    if path.is_dir():
        raise InputValueError(f"speed profile {path} is a directory; give a CSV file")
    if not path.is_file():
        raise InputValueError(f"speed profile {path} not found")
    what = f"speed profile {path}"
    size = path.stat().st_size
    if size > MAX_PROFILE_BYTES:
        raise InputValueError(f"{what} is {size} bytes; at most {MAX_PROFILE_BYTES} are read "
                              f"(a profile has at most {MAX_PROFILE_ROWS} rows): thin it out, or split the run")
    try:
        with open(path, encoding="utf-8", newline="") as handle:
            numbers = _read_columns(path, what, handle)
    except (UnicodeDecodeError, OSError, csv.Error) as exc:
        raise InputValueError(f"speed profile {path} cannot be read as CSV: "
                              f"{str(exc).splitlines()[0]}") from None
    speeds = _speed_column(numbers, what)
    return check_profile(numbers["time_s"], speeds, what=what)


def _content_lines(handle):
    """``(line number, text before any '#')`` of the lines that hold something (a BOM dropped)."""
    for number, line in enumerate(handle, 1):
        if number == 1:
            line = line.removeprefix("\ufeff")
        text = line.split("#", 1)[0].rstrip("\r\n")
        if text.strip():
            yield number, text


def _check_header(header: list[str], what: str) -> None:
    duplicated = sorted({name for name in header if name and header.count(name) > 1})
    if duplicated:
        raise InputValueError(f"{what} names column {', '.join(duplicated)} more than once; name each once")
    if "speed_mps" not in header and "speed_kmh" not in header:
        raise InputValueError(
            f"{what} needs columns time_s and speed_mps (or speed_kmh); it has {', '.join(header) or 'none'}"
        )
    if "time_s" not in header:
        raise InputValueError(f"{what} has no time_s column; it has {', '.join(header)}")


def _read_columns(path: Path, what: str, handle) -> dict[str, np.ndarray]:
    """The columns ``time_s``, ``speed_mps``, ``speed_kmh`` (those present) as float arrays, read line by line.

    Only those cells are kept (in `array.array`, 8 bytes a number); the first cell of each column
    that is not a finite number is remembered and reported once the file is read, column by column.
    """
    lines = _content_lines(handle)
    numbered = []

    def texts():
        for number, text in lines:
            numbered.append(number)
            yield text

    reader = csv.reader(texts(), skipinitialspace=True)
    header = next(reader, None)
    if header is None:
        raise InputValueError(f"speed profile {path} cannot be read as CSV: No columns to parse from file")
    header = [name.strip() for name in header]
    _check_header(header, what)
    wanted = {column: header.index(column) for column in _COLUMNS if column in header}
    values = {column: array.array("d") for column in wanted}
    first_bad: dict = {}
    for row, cells in enumerate(reader, 1):
        if len(cells) > len(header):
            raise InputValueError(f"speed profile {path} cannot be read as CSV: Expected {len(header)} "
                                  f"fields in line {numbered[-1]}, saw {len(cells)}")
        if row > MAX_PROFILE_ROWS:
            raise InputValueError(f"{what} has more than {MAX_PROFILE_ROWS} rows; at most {MAX_PROFILE_ROWS} are "
                                  "read: thin it out (the speed is smooth between rows), or split the run")
        del numbered[:-1]
        for column, index in wanted.items():
            cell = cells[index] if index < len(cells) else ""
            value = _cell_number(cell)
            if value is None or not math.isfinite(value):
                first_bad.setdefault(column, (row, cell, value))
                value = math.nan
            values[column].append(value)
    for column in _COLUMNS:
        if column in first_bad:
            raise InputValueError(_bad_cell(path, column, *first_bad[column]))
    return {column: np.array(numbers, dtype=float) for column, numbers in values.items()}


def _bad_cell(path: Path, column: str, row: int, cell: str, value) -> str:
    """The message for the first cell of a column that is not a finite number."""
    text = cell.strip()
    if text in _MISSING:
        shown = "nan"
    elif value is None:
        shown = plain(text)
    elif math.isinf(value) and text.lstrip("+-").lower() not in ("inf", "infinity"):
        shown = f"{plain(text[:12] + '...' if len(text) > 15 else text)} (too large for a number)"
    else:
        shown = plain(value)
    return f"speed profile {path}: {column} in data row {row} is {shown}, not a finite number"


def _speed_column(columns: Mapping, what: str) -> np.ndarray:
    """Speeds in m/s from ``speed_mps`` and/or ``speed_kmh``; the two must agree if both are there."""
    kmh = None if "speed_kmh" not in columns else np.asarray(columns["speed_kmh"], dtype=float) / KMH_PER_MPS
    if "speed_mps" not in columns:
        return kmh
    mps = np.asarray(columns["speed_mps"], dtype=float)
    if kmh is not None and mps.shape == kmh.shape:
        differ = ~np.isclose(mps, kmh, rtol=_UNIT_AGREEMENT, atol=1e-6)
        if differ.any():
            row = int(np.flatnonzero(differ)[0])
            raise InputValueError(
                f"{what}: speed_mps {plain(mps[row])} and speed_kmh {plain(kmh[row] * KMH_PER_MPS)} "
                f"(= {kmh[row]:.6g} m/s) disagree in data row {row + 1}; give one speed column"
            )
    return mps


def _cell_number(cell: str) -> float | None:
    """A cell's number (NaN for a missing value), or None if it is not a number."""
    text = cell.strip()
    if text in _MISSING:
        return math.nan
    if "_" in text:  # float() takes "1_000"; a CSV reader does not
        return None
    try:
        return float(text)
    except (ValueError, OverflowError):
        return None


def check_profile(times, speeds, *, what: str = "speed profile") -> SpeedProfile:
    """A `SpeedProfile` of rows that pass every check of `read_speed_profile` (the monotone rule)."""
    times = np.asarray(times, dtype=float).ravel()
    speeds = np.asarray(speeds, dtype=float).ravel() + 0.0  # + 0.0: a row of -0 is 0
    if times.size == 0:
        raise InputValueError(f"{what} has no rows")
    if times.shape != speeds.shape:
        raise InputValueError(f"{what}: {times.size} times but {speeds.size} speeds")
    for name, values in (("time", times), ("speed", speeds)):
        bad = ~np.isfinite(values)
        if bad.any():
            raise InputValueError(
                f"{what}: {name} {plain(values[bad][0])} in row {int(np.flatnonzero(bad)[0]) + 1} "
                "is not finite"
            )
    negative = speeds < 0
    if negative.any():
        row = int(np.flatnonzero(negative)[0])
        raise InputValueError(
            f"{what}: speed {speeds[row]:g} m/s in row {row + 1} is negative; speeds must be >= 0 m/s"
        )
    with np.errstate(over="ignore", invalid="ignore"):
        steps = np.diff(times)
    if (steps <= 0).any():
        row = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise InputValueError(
            f"{what}: time {times[row]:g} s in row {row + 1} does not increase "
            f"(previous {times[row - 1]:g} s)"
        )
    if not np.isfinite(steps).all():
        raise InputValueError(f"{what}: times {times[0]:g}-{times[-1]:g} s span more than a float can hold")
    with np.errstate(all="ignore"):  # rows so far apart that the cubic overflows are refused below
        profile = SpeedProfile(times, speeds)
        _check_acceleration(profile, what)
    return profile


def _check_range(profile: SpeedProfile, what: str) -> None:
    """Refuse a profile (with given row accelerations) whose speed dips below 0 between two rows."""
    if len(profile) < 2:
        return
    lowest, _ = profile.segment_ranges()
    if (lowest < -1e-12).any():
        row = int(np.argmax(lowest < -1e-12))
        raise InputValueError(f"{what}: between rows {row + 1} and {row + 2} the speed would fall to "
                              f"{lowest[row]:.4g} m/s; speeds must stay >= 0 m/s")


def _check_acceleration(profile: SpeedProfile, what: str) -> None:
    """Refuse a profile whose acceleration anywhere exceeds `MAX_ACCEL_MPS2` (the legs would jump)."""
    peak, row = profile.peak_acceleration()
    if not math.isfinite(peak):  # e.g. 0 -> 1e308 m/s: the interpolation overflows
        t, v = profile.time_s, profile.speed_mps
        raise InputValueError(
            f"{what}: the speed changes from {v[row]:.6g} m/s at {t[row]:.6g} s to {v[row + 1]:.6g} m/s at "
            f"{t[row + 1]:.6g} s (rows {row + 1}-{row + 2}), an acceleration too large to compute; at most "
            f"{MAX_ACCEL_MPS2:g} m/s^2 (the legs would jump)"
        )
    if peak > MAX_ACCEL_MPS2:
        t, v = profile.time_s, profile.speed_mps
        raise InputValueError(
            f"{what}: the speed changes from {v[row]:.6g} m/s at {t[row]:.6g} s to {v[row + 1]:.6g} m/s at "
            f"{t[row + 1]:.6g} s (rows {row + 1}-{row + 2}), an acceleration of {peak:.4g} m/s^2 on the "
            f"smooth interpolation; at most {MAX_ACCEL_MPS2:g} m/s^2 (the legs would jump): spread the change "
            "over more time (e.g. --start-distance-m / --stop-distance-m)"
        )


def as_speed_profile(speed_profile) -> SpeedProfile:
    """Normalise a speed profile and check it.

    Parameters
    ----------
    speed_profile : float, tuple, table or path
        A constant speed (m/s, >= 0; 0 stands); a ``(time_s, speed_mps)`` pair of arrays (s,
        m/s); a table with columns ``time_s`` and ``speed_mps`` (or ``speed_kmh``): a
        `SpeedProfile`, any `Table`, a mapping of arrays or a `pandas.DataFrame`; or the path of
        a CSV file (`read_speed_profile`).

    Returns
    -------
    SpeedProfile
        ``time_s`` (s), ``speed_mps`` (m/s), checked (see `read_speed_profile`). A `SpeedProfile`
        keeps its own row accelerations.

    Raises
    ------
    InputValueError
        Not one of these, or rows that fail the checks.
    """
    if isinstance(speed_profile, (str, os.PathLike)):
        return read_speed_profile(speed_profile)
    speed_profile = unmasked(speed_profile, "speed profile")
    if isinstance(speed_profile, (bool, np.bool_, complex, np.complexfloating, np.timedelta64, np.datetime64)):
        raise InputValueError(f"speed profile {plain(speed_profile)} is not a speed in m/s (a real number >= 0, "
                              "0 stands), a (time_s, speed_mps) pair, a table or a CSV path")
    if isinstance(speed_profile, SpeedProfile):
        checked = check_profile(speed_profile.time_s, speed_profile.speed_mps)
        if np.isfinite(speed_profile.acceleration_mps2).all() and \
                speed_profile.acceleration_mps2.shape == checked.time_s.shape:
            checked = SpeedProfile(checked.time_s, checked.speed_mps, speed_profile.acceleration_mps2)
            _check_acceleration(checked, "speed profile")
            _check_range(checked, "speed profile")
        return checked
    if isinstance(speed_profile, Mapping) or hasattr(speed_profile, "columns"):
        return _from_table(speed_profile)
    if isinstance(speed_profile, tuple) and len(speed_profile) == 2:
        return check_profile(*(_column(part, name) for part, name in zip(speed_profile, ("times", "speeds"))))
    try:
        value = float(speed_profile)
    except (TypeError, ValueError, OverflowError):
        raise InputValueError(
            f"speed profile {plain(speed_profile)} is not a speed in m/s, a (time_s, speed_mps) pair, "
            "a table or DataFrame (time_s, speed_mps) or a CSV path"
        ) from None
    if not math.isfinite(value):
        raise InputValueError(f"speed {plain(value)} is not a finite number; "
                              "give a speed in m/s >= 0 (0 stands)")
    if value < 0:
        raise InputValueError(f"speed {value:g} m/s is negative; give a speed in m/s >= 0 (0 stands)")
    return check_profile([0.0], [value])


def _column(values, name: str) -> np.ndarray:
    """One column of a ``(time_s, speed_mps)`` pair as a 1-d float array, or one line saying why it is not one."""
    values = unmasked(values, f"speed profile {name}")
    try:
        array = np.asarray(values)
        if array.dtype.kind in "bcmMV" or array.ndim > 1:
            raise TypeError
        return array.astype(float).ravel()
    except (TypeError, ValueError, OverflowError):
        raise InputValueError(f"speed profile {name} {plain(values)} are not a 1-d sequence of real numbers "
                              "(s for times, m/s for speeds)") from None


def _from_table(table) -> SpeedProfile:
    what = f"speed profile {type(table).__name__}"
    columns = list(getattr(table, "columns", table))
    duplicated = sorted({str(name) for name in columns if columns.count(name) > 1})
    if duplicated:
        raise InputValueError(f"{what} names column {', '.join(duplicated)} more than once; name each once")
    if "speed_mps" not in table and "speed_kmh" not in table:
        raise InputValueError(f"{what} needs time_s and speed_mps (or speed_kmh) columns")
    if "time_s" not in table:
        raise InputValueError(f"{what} needs a time_s column")
    speeds = _speed_column({name: _column(table[name], name) for name in ("speed_mps", "speed_kmh") if name in table},
                           what)
    return check_profile(_column(table["time_s"], "time_s"), speeds, what=what)
