"""`GaitController`'s reads of its table that keep no state: angles and stride frequency at any speed and phase."""

from __future__ import annotations

from ..errors import InputValueError
from ..trajectory.output import JOINTS
from .inputs import finite_number
from .table import TableReader

__all__ = ["TableQueries"]


class TableQueries:
    """The table's angles and stride frequency at given speeds (clipped to ``[0, top]``) and phases; no state.

    A mixin of `GaitController`: it reads the controller's ``_reader`` (`TableReader`) and ``_top`` (m/s).
    """

    _reader: TableReader
    _top: float

    def angles_at(self, speed_mps, phase) -> dict:
        """The table's setpoints (deg) at speeds (m/s, clipped to [0, top]) and phases (cycles); no state.

        Parameters
        ----------
        speed_mps, phase : float or array_like
            One speed and phase, or arrays of the same shape.

        Returns
        -------
        dict
            ``"<joint>_deg"`` for each of `JOINTS`: a float, or an array of the inputs' shape.
        """
        import numpy as np

        if np.ndim(speed_mps) == 0 and np.ndim(phase) == 0:
            speed = min(max(finite_number(speed_mps, "speed", "m/s"), 0.0), self._top)
            values = self._reader.angles(speed, finite_number(phase, "phase", "cycles"))
            return {f"{joint}_deg": value for joint, value in zip(JOINTS, values)}
        speeds, phases = np.broadcast_arrays(np.asarray(speed_mps, dtype=float), np.asarray(phase, dtype=float))
        if not (np.isfinite(speeds).all() and np.isfinite(phases).all()):
            raise InputValueError("speeds and phases must be finite numbers (m/s, cycles)")
        clipped = np.clip(speeds, 0.0, self._top).ravel().tolist()
        rows = np.array([self._reader.angles(v, p) for v, p in zip(clipped, phases.ravel().tolist())]).reshape(
            speeds.shape + (len(JOINTS),))
        return {f"{joint}_deg": rows[..., k] for k, joint in enumerate(JOINTS)}

    def stride_frequency_hz(self, speed_mps: float) -> float:
        """Stride frequency (Hz) at a speed (m/s, clipped to [0, top])."""
        return self._reader.stride_frequency_hz(min(max(finite_number(speed_mps, "speed", "m/s"), 0.0), self._top))
