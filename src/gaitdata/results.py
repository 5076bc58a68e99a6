"""`GaitParameters`: what `GaitModel.params` returns (values with units, provenance, intervals)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .parameters import KMH_PER_MPS
from .scaling import Polynomials

__all__ = ["GaitParameters", "IntervalSource"]


def _plain_value(value):
    """A value as JSON shows it: floats (NaN as None), lists for arrays, bools."""
    if isinstance(value, np.ndarray):
        return [_plain_value(v) for v in value.tolist()]
    if isinstance(value, (float, np.floating)):
        return None if not math.isfinite(value) else float(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


@dataclass(frozen=True)
class GaitParameters(Mapping):
    """Named, unit-suffixed gait parameters at one speed or an array of speeds.

    A mapping from parameter name (``step_length_m``, ``knee_swing_flexion_pct``, ...) to a
    float (scalar speed) or an array (array of speeds; NaN where a parameter does not exist
    for the gait chosen at that speed). Names end in their unit (`gaitdata.parameters`).

    Attributes
    ----------
    speed_mps : float or ndarray
        The speed(s) asked for, m/s.
    gait : str or ndarray of str
        ``"walk"``, ``"run"`` or, inside the walk -> run band of ``gait="auto"``, ``"walk+run"``
        (the planner's blend; `run_weight` says how much runs) per speed.
    population : str
        ``"adult"`` or ``"child"``.
    model_set : str
        ``"refit"`` or ``"yi2013"`` (``model`` is the old name of this attribute).
    leg_length_m : float
        The leg length the values are for, m (NaN for arrays that mix gaits of different
        reference leg lengths).
    units : dict
        Parameter name -> unit.
    provenance : dict
        Parameter name -> which model set (and fit) the value came from, or ``"derived"``.
    extrapolated : bool or ndarray of bool
        True where a speed lies outside the data domain of the model (only with ``extrapolate=True``)
        or of one of its parameters (see `outside_data`).
    outside_data : dict
        Parameter name -> (low, high) m/s of its own data, for the parameters whose data do not
        cover a requested speed although the model's domain does (e.g. the arm swing of walking,
        measured from 0.91 m/s; a published equation fitted to fewer speeds than its table's range).
    blend_run_weight : float or ndarray, optional
        Weight of running per speed where the values are the walk -> run blend (see `run_weight`).

    Examples
    --------
    >>> from gaitdata import GaitModel
    >>> p = GaitModel.load().params(1.39, height_cm=180)
    >>> p.gait, p.model_set, p.units["knee_swing_flexion_deg"]
    ('walk', 'refit', 'deg')
    >>> low, high = p.prediction_intervals["step_length_m"]   # a new person's value, 95 %
    >>> bool(low < p["step_length_m"] < high)
    True
    >>> "values" in p.to_dict() and "provenance" in p.to_dict()   # what ``gaitdata params --json`` prints
    True
    """

    data: dict
    speed_mps: object
    gait: object
    population: str
    model_set: str
    leg_length_m: float
    units: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    extrapolated: object = False
    _intervals: tuple = field(default=(), repr=False, compare=False)
    outside_data: dict = field(default_factory=dict)
    blend_run_weight: object = None
    _interval_overrides: dict = field(default_factory=dict, repr=False, compare=False)

    def __getitem__(self, key):
        return self.data[key]

    def __iter__(self):
        return iter(self.data)

    def __len__(self):
        return len(self.data)

    @property
    def model(self) -> str:
        """The model set (old name of `model_set`)."""
        return self.model_set

    @property
    def run_weight(self):
        """Weight of running in the motion at each speed: 0 walking, 1 running, between in the walk -> run blend."""
        if self.blend_run_weight is not None:
            return self.blend_run_weight
        if isinstance(self.gait, np.ndarray):
            return (self.gait == "run").astype(float)
        return 1.0 if self.gait == "run" else 0.0

    @property
    def prediction_intervals(self) -> dict:
        """Name -> (low, high): 95 % prediction interval of a new person's value, in the value's unit.

        Only for fitted parameters whose coefficient entry has a ``prediction`` block (the refit:
        between-subject spread and the fit's uncertainty, counting subjects or groups as the
        independent units); derived and published values have none. In the walk -> run blend
        the half width is the two gaits' half widths mixed by the run weight (`run_weight`).
        """
        out: dict = {}
        for source in self._intervals:
            widths = source.polynomials.half_widths(source.speeds, source.leg_length_m)
            for name, width in zip(source.names, widths):
                if width is None:
                    continue
                value = self.data[name] if source.mask is None else self.data[name][source.mask]
                if source.mask is None:
                    out[name] = (value - width, value + width)
                else:
                    low, high = out.setdefault(
                        name, (np.full(len(source.mask), np.nan), np.full(len(source.mask), np.nan)))
                    low[source.mask], high[source.mask] = value - width, value + width
        for name, (mask, low, high) in self._interval_overrides.items():
            if mask is None:
                out[name] = (low, high)
                continue
            lows, highs = out.setdefault(name, (np.full(len(mask), np.nan), np.full(len(mask), np.nan)))
            lows, highs = np.array(lows, dtype=float), np.array(highs, dtype=float)
            lows[mask], highs[mask] = low, high
            out[name] = (lows, highs)
        return out

    def to_dict(self) -> dict:
        """JSON-ready dictionary (scalars as floats, arrays as lists; NaN as None)."""
        gait = self.gait.tolist() if isinstance(self.gait, np.ndarray) else self.gait
        return {
            "speed_mps": _plain_value(self.speed_mps),
            "speed_kmh": _plain_value(np.asarray(self.speed_mps) * KMH_PER_MPS),
            "gait": gait,
            "population": self.population,
            "model": self.model_set,
            "model_set": self.model_set,
            "leg_length_m": _plain_value(self.leg_length_m),
            "extrapolated": _plain_value(self.extrapolated),
            "run_weight": _plain_value(self.run_weight if isinstance(self.run_weight, np.ndarray)
                                       else float(self.run_weight)),
            "values": {k: _plain_value(v) for k, v in self.data.items()},
            "units": dict(self.units),
            "provenance": dict(self.provenance),
            "prediction_interval_95": {k: [_plain_value(lo), _plain_value(hi)]
                                       for k, (lo, hi) in self.prediction_intervals.items()},
            "outside_data_mps": {k: list(v) for k, v in self.outside_data.items()},
        }

    def to_frame(self):
        """One row per speed, one column per parameter (plus speed and gait); needs pandas."""
        import pandas as pd  # optional dependency: only this method needs it

        data = {"speed_mps": np.atleast_1d(self.speed_mps), "gait": np.atleast_1d(self.gait)}
        data.update({k: np.atleast_1d(v) for k, v in self.data.items()})
        return pd.DataFrame(data)


class IntervalSource(NamedTuple):
    """What a `GaitParameters` needs to compute its prediction intervals when asked (one gait's part).

    A named tuple (a dataclass costs about a millisecond of start-up to build).
    """

    names: tuple
    polynomials: Polynomials
    speeds: object
    leg_length_m: float
    mask: object = None
