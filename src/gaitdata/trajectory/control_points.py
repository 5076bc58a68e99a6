"""Control points of one joint from a mapping of parameter names (Yi et al. 2013, Figure 3).

The hip (thigh to the vertical, flexion positive) is controlled at maximum flexion and
extension, the knee at stance flexion, stance extension, swing flexion and swing extension;
each control point is an angle and the % of the gait cycle at which it occurs.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .._checks import plain
from ..errors import InputValueError
from ..parameters import JOINT_EXTREMA

__all__ = ["STANDING_POSE_DEG", "HUMAN_RANGE_DEG", "JOINT_RANGE_DEG", "control_points", "cyclic_order",
           "segment_bounds_pct"]

#: Standing pose, deg: thigh vertical, knee straight (the shoulders' standing rule makes them 0: arms hanging).
STANDING_POSE_DEG: dict[str, float] = {"hip": 0.0, "knee": 0.0}
#: Generous sanity bounds (deg) on thigh-to-vertical and knee flexion (chosen for that purpose, not
#: taken from a source).
HUMAN_RANGE_DEG: dict[str, tuple[float, float]] = {"hip": (-60.0, 100.0), "knee": (-15.0, 160.0)}
#: The stated joint ranges, deg: every planned setpoint lies inside them, or nothing is returned
#: (`gaitdata.trajectory.evaluate.check_setpoints`). Hip and knee: `HUMAN_RANGE_DEG`; shoulder
#: (upper arm to the vertical, forward positive): from horizontal behind to straight up, gaitdata's
#: bound, not from a source; measured running arms reach 71 deg behind the vertical (Hamner 2013's
#: IK, a runner at 5 m/s), the measured arm swing at the top of the running domain with the largest
#: shoulder factor about 74 deg.
JOINT_RANGE_DEG: dict[str, tuple[float, float]] = {**HUMAN_RANGE_DEG, "shoulder": (-90.0, 180.0)}


def control_points(params: Mapping, joint: str, *,
                   hip_flexion_share: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Control points of one joint, in the canonical order of `JOINT_EXTREMA`.

    Parameters
    ----------
    params : mapping
        Names ``<extremum>_deg`` and ``<extremum>_pct`` (``hip_flexion_deg``, ...), floats or
        arrays of the same shape (one entry per speed). Instead of the angles, a model set may give
        ranges (``hip_range_deg``, ``knee_stance_range_deg``, ``knee_swing_range_deg``; the
        ``yi2013`` walking set): then the knee is 0 deg at heel contact (swing extension) and heel
        off (stance extension), as Yi et al. 2013 assume for walking, stance flexion = stance range,
        swing flexion = swing range, and the hip range is split as ``flexion = share * range``,
        ``extension = -(1 - share) * range``.
    joint : {"hip", "knee"}
    hip_flexion_share : float
        Share of the hip range that lies in flexion, used only with ``hip_range_deg``.

    Returns
    -------
    pct, deg : ndarray
        Shape ``(K,) + shape of the values``: % gait cycle (as given, not reduced modulo 100) and
        angle in degrees of each extremum, in canonical order.

    Raises
    ------
    InputValueError
        A needed name is missing or a value is not finite.
    """
    if joint not in JOINT_EXTREMA:
        raise InputValueError(f"joint {joint!r} is not known; choose one of {', '.join(JOINT_EXTREMA)}")
    names = JOINT_EXTREMA[joint]

    def get(key):
        if key not in params:
            raise InputValueError(
                f"the parameters have no {key!r}; the planner needs {', '.join(n + '_deg' for n in names)} "
                f"(or the ranges) and {', '.join(n + '_pct' for n in names)}"
            )
        value = np.asarray(params[key], dtype=float)
        bad = ~np.isfinite(value)
        if bad.any():
            where = f" in {int(bad.sum())} of {value.size} speeds" if value.ndim else ""
            raise InputValueError(f"parameter {key} is not finite ({plain(value[bad][0])}{where})")
        return value

    pct = np.stack([get(f"{n}_pct") for n in names])
    if all(f"{n}_deg" in params for n in names):
        deg = np.stack([get(f"{n}_deg") for n in names])
    elif joint == "hip" and "hip_range_deg" in params:
        span = get("hip_range_deg")
        deg = np.stack([hip_flexion_share * span, -(1.0 - hip_flexion_share) * span])
    elif joint == "knee" and "knee_stance_range_deg" in params and "knee_swing_range_deg" in params:
        stance, swing = get("knee_stance_range_deg"), get("knee_swing_range_deg")
        zero = np.zeros_like(stance)
        deg = np.stack([stance, zero, swing, zero])
    else:
        get(f"{names[0]}_deg")  # raises with the list of what is needed
        raise AssertionError  # pragma: no cover
    return pct, deg


def cyclic_order(pct) -> np.ndarray:
    """Order of control points round the cycle.

    The canonical order if their times increase cyclically in it, else the order of the times
    modulo 100 (e.g. the ``yi2013`` walking knee, whose printed stance labels put 'extension'
    before 'flexion').

    Parameters
    ----------
    pct : array_like, shape (K,)
        % gait cycle of each control point in canonical order.

    Returns
    -------
    ndarray of int
        A permutation of ``range(K)``.
    """
    pct = np.asarray(pct, dtype=float)
    gaps = np.diff(np.concatenate([pct, pct[:1] + 100.0])) % 100.0
    if np.isclose(gaps.sum(), 100.0) and (gaps > 0).all():
        return np.arange(pct.size)
    return np.argsort(pct % 100.0, kind="stable")


def segment_bounds_pct(pct: np.ndarray) -> np.ndarray:
    """Segment bounds ``0, ..., 100`` (% cycle after the first control point) of control phases in cyclic order.

    Parameters
    ----------
    pct : ndarray, shape (N, K)
        % gait cycle of the K control points at each of N speeds, in cyclic order.

    Returns
    -------
    ndarray, shape (N, K + 1)
        0, then each later control point's phase after the first modulo 100, then 100.
    """
    n = pct.shape[0]
    return np.concatenate([np.zeros((n, 1)), (pct[:, 1:] - pct[:, :1]) % 100.0, np.full((n, 1), 100.0)], axis=1)


# ---------------------------------------------------------------------------------------------
