"""What the planner returns: named columns of NumPy arrays (`Table`), a planned `Trajectory` and its files.

The runtime needs NumPy alone; each table offers ``to_frame()``, which imports pandas when called
(``pip install 'gaitdata[frames]'``) and copies ``attrs`` into ``DataFrame.attrs``. A `Trajectory`
writes CSV and ``.npz`` through `gaitdata.trajectory.writer` (metadata, derivative columns, units,
joint map).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import InputValueError
from .writer import PHASE_DEFINITION, Writable, check_csv_path

__all__ = ["COLUMNS", "ANGLE_COLUMNS", "JOINTS", "CSV_FLOAT_FORMAT", "Table", "Trajectory", "Cycle",
           "check_csv_path", "PHASE_DEFINITION"]

#: Columns of a planned trajectory, in order (the design contract).
COLUMNS = (
    "time_s", "phase", "speed_mps",
    "hip_left_deg", "hip_right_deg", "knee_left_deg", "knee_right_deg",
    "shoulder_left_deg", "shoulder_right_deg",
)
#: The joint-angle columns (deg) of `COLUMNS`.
ANGLE_COLUMNS = COLUMNS[3:]
#: Joints of a trajectory (``<joint>_deg`` are the angle columns): the keys of `Trajectory.angles_deg`.
JOINTS = tuple(name[: -len("_deg")] for name in ANGLE_COLUMNS)
#: Number format of every value in a trajectory CSV (degrees, seconds, cycles, m/s).
CSV_FLOAT_FORMAT = "%.6f"
#: Samples per block when a trajectory in memory is written.
_BLOCK_SAMPLES = 1 << 16


class Table:
    """Columns of equal length under their names, with pandas only in `to_frame`.

    Parameters
    ----------
    columns : mapping of str to array_like
        Column name -> values (numbers become float ndarrays; sequences of str stay lists).
    attrs : dict, optional
        What the values came from (e.g. ``{"plan": ...}``); copied into ``DataFrame.attrs``.

    Examples
    --------
    >>> table = Table({"speed_mps": [1.0, 1.5], "gait": ["walk", "walk"]})
    >>> table.columns, len(table)
    (('speed_mps', 'gait'), 2)
    >>> table["speed_mps"].tolist()
    [1.0, 1.5]
    >>> table.rows()[1]
    {'speed_mps': 1.5, 'gait': 'walk'}
    """

    def __init__(self, columns: Mapping, *, attrs: dict | None = None):
        self._columns = {str(name): _column(values) for name, values in columns.items()}
        lengths = {len(values) for values in self._columns.values()}
        if len(lengths) > 1:
            raise InputValueError(f"table columns differ in length: {sorted(lengths)}")
        self.attrs = dict(attrs or {})

    @property
    def columns(self) -> tuple[str, ...]:
        """Column names, in order."""
        return tuple(self._columns)

    def __getitem__(self, column: str):
        """The values of one column."""
        try:
            return self._columns[column]
        except KeyError:
            raise KeyError(f"no column {column!r}; the columns are {', '.join(self._columns)}") from None

    def __contains__(self, column) -> bool:
        """Whether the table has this column."""
        return column in self._columns

    def __iter__(self):
        """The column names, as a mapping's keys."""
        return iter(self._columns)

    def __len__(self) -> int:
        """Number of rows."""
        return len(next(iter(self._columns.values()))) if self._columns else 0

    def __repr__(self) -> str:
        """Rows and column names."""
        return f"<{type(self).__name__}: {len(self)} rows x {', '.join(self.columns)}>"

    def rows(self) -> list[dict]:
        """One dict per row, column name -> plain Python value."""
        values = [self._columns[c].tolist() if isinstance(self._columns[c], np.ndarray) else self._columns[c]
                  for c in self.columns]
        return [dict(zip(self.columns, row)) for row in zip(*values)]

    def to_frame(self):
        """The table as a `pandas.DataFrame` (imports pandas; ``attrs`` copied into ``DataFrame.attrs``)."""
        pd = _pandas()
        frame = pd.DataFrame({name: self._columns[name] for name in self.columns})
        frame.attrs = _copy_attrs(self.attrs)
        return frame


class _Planned(Table):
    """A table that a plan made: ``attrs["plan"]`` (see `plan_trajectory`) and its notes."""

    @property
    def plan(self) -> dict:
        """How the values were planned (see `plan_trajectory`)."""
        return self.attrs["plan"]

    @property
    def notes(self) -> list[str]:
        """What `GaitModel.gait_notes` says of the gaits the samples reach (lines a user must be shown)."""
        return self.plan["notes"]


class Trajectory(_Planned, Writable):
    """Joint-angle setpoints of `plan_trajectory`: the columns `COLUMNS` as NumPy arrays.

    Parameters
    ----------
    values : ndarray, shape (9, n)
        One row per column of `COLUMNS`, in that order.
    plan : dict
        How the setpoints were planned (see `plan_trajectory`).

    Attributes
    ----------
    time_s : ndarray
        Sample times, s (``k / rate_hz``).
    phase : ndarray
        Right-leg phase, gait cycles, cumulative (0 = right heel contact); see `PHASE_DEFINITION`.
    speed_mps : ndarray
        Speed at each sample, m/s.
    angles_deg : dict of str to ndarray
        Joint (``hip_left``, ``hip_right``, ``knee_left``, ``knee_right``, ``shoulder_left``,
        ``shoulder_right``) -> angle, deg, flexion positive (hip = thigh to the vertical).
    plan : dict
        The model set, leg lengths, domains, rules and templates used, ``gaits_used`` (the gaits
        the samples reach) and ``notes`` (lines a user must be shown), rate and duration.
    notes : list of str
        ``plan["notes"]``.

    Notes
    -----
    ``trajectory["hip_left_deg"]`` returns a column as ``DataFrame`` indexing did, and
    ``attrs["plan"]`` is `plan`, so code written for the former DataFrame keeps working.
    The arrays are views of one ``(9, n)`` block, shared with `to_frame`'s DataFrame (no copy).
    """

    def __init__(self, values: np.ndarray, plan: dict):
        values = np.asarray(values, dtype=float)
        if values.ndim != 2 or values.shape[0] != len(COLUMNS):
            raise InputValueError(f"a trajectory needs {len(COLUMNS)} rows of values, "
                                  f"not shape {values.shape}")
        self._values = values
        self._columns = dict(zip(COLUMNS, values))
        self.attrs = {"plan": plan}

    @property
    def time_s(self) -> np.ndarray:
        """Sample times, s."""
        return self._values[0]

    @property
    def phase(self) -> np.ndarray:
        """Right-leg phase, gait cycles (cumulative)."""
        return self._values[1]

    @property
    def speed_mps(self) -> np.ndarray:
        """Speed at each sample, m/s."""
        return self._values[2]

    @property
    def angles_deg(self) -> dict[str, np.ndarray]:
        """Joint name (e.g. ``"knee_right"``) -> angle at each sample, deg."""
        return {joint: self._values[3 + i] for i, joint in enumerate(JOINTS)}

    def to_numpy(self) -> np.ndarray:
        """All columns as one ``(n, 9)`` array (a transposed view), as ``DataFrame.to_numpy`` gave."""
        return self._values.T

    def to_frame(self):
        """The setpoints as a `pandas.DataFrame`: columns `COLUMNS`, ``attrs["plan"]`` (imports pandas)."""
        pd = _pandas()
        frame = pd.DataFrame(self._values.T, columns=list(COLUMNS), copy=False)
        frame.attrs = _copy_attrs(self.attrs)
        return frame

    def blocks(self):
        """The samples as (9, m) blocks (views), in order: what the writers read."""
        for begin in range(0, self._values.shape[1], _BLOCK_SAMPLES):
            yield self._values[:, begin:begin + _BLOCK_SAMPLES]


class Cycle(_Planned):
    """One gait cycle of `plan_cycle`: ``cycle_pct`` (% cycle), ``hip_deg``, ``knee_deg``, ``shoulder_deg``.

    Attributes
    ----------
    plan : dict
        As `Trajectory.plan`.
    notes : list of str
        ``plan["notes"]``.
    """


def _pandas():
    """pandas, imported when a table is turned into a DataFrame (the runtime needs NumPy alone)."""
    try:
        import pandas
    except ImportError as exc:
        raise ImportError(f"to_frame() needs pandas ({exc}); install it with "
                          "pip install 'gaitdata[frames]'") from None
    return pandas


def _column(values):
    if isinstance(values, np.ndarray):
        return values
    values = list(values)
    if values and all(isinstance(v, str) for v in values):
        return values
    return np.asarray(values, dtype=float)


def _copy_attrs(attrs: dict) -> dict:
    """A copy of ``attrs`` one level deep (a DataFrame's attrs should not alias the table's)."""
    return {key: dict(value) if isinstance(value, dict) else list(value) if isinstance(value, list) else value
            for key, value in attrs.items()}
