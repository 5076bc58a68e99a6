"""The controller's feed-forward: each setpoint's velocity and acceleration by the chain rule through the table.

A table's ``motion(v, phase)`` gives an angle ``A`` and its partials in phase and speed (``A_p``,
``A_pp``, ``A_v``, ``A_pv``, ``A_vv``); with the phase's rate ``p'`` (cycles/s) and its change
``p''``, and the shape speed's ``v'`` (m/s^2) and ``v''``, the angle moves at
``A_p p' + A_v v'`` (deg/s) and accelerates at ``A_pp p'^2 + 2 A_pv p' v' + A_vv v'^2 + A_p p''
+ A_v v''`` (deg/s^2). `GaitController` (step 8 of `gaitdata.controller.loop`) and the C
controller (``gd_target_motion``) compute it so; `FEED_FORWARD_RULE` says it in the exports'
metadata.
"""

from __future__ import annotations

__all__ = ["target_motion", "motion_rates_of", "FEED_FORWARD_RULE"]

#: How a controller gets the feed-forward from a table (the exports' metadata ``feed_forward``).
FEED_FORWARD_RULE = (
    "velocity = dA/dphase x phase rate + dA/dspeed x speed rate (deg/s); acceleration = d2A/dphase2 x phase rate^2 "
    "+ 2 d2A/(dphase dspeed) x phase rate x speed rate + d2A/dspeed2 x speed rate^2 + dA/dphase x phase "
    "acceleration + dA/dspeed x speed acceleration (deg/s^2), A the table's angle at the shape speed and phase; "
    "phase in cycles, speed in m/s. The derivatives in phase and speed are those of the table's own interpolation "
    "(GaitController: TableReader.motion, CompactReader.motion; C: gd_table_motion); GaitController takes the "
    "rates over one tick."
)


def target_motion(motion: tuple, phase_rate: float, shape_rate: float, phase_accel: float,
                  shape_accel: float) -> tuple[list, list]:
    """The angles' velocities (deg/s) and accelerations (deg/s^2) by the chain rule (module docstring).

    Parameters
    ----------
    motion : tuple of six lists
        A reader's ``motion(v, phase)``: angle, d/d phase, d^2/d phase^2, d/d speed, d^2/(d phase
        d speed), d^2/d speed^2 (deg, per cycle and per m/s), each in `JOINTS` order.
    phase_rate, phase_accel : float
        The phase's rate and its change, cycles/s and cycles/s^2.
    shape_rate, shape_accel : float
        The shape speed's rate and its change, m/s^2 and m/s^3.

    Returns
    -------
    (list, list)
        Velocities (deg/s) and accelerations (deg/s^2), `JOINTS` order.
    """
    _, d_phase, d_phase2, d_speed, d_cross, d_speed2 = motion
    p2, pv, v2 = phase_rate * phase_rate, 2.0 * phase_rate * shape_rate, shape_rate * shape_rate
    velocity = [a * phase_rate + b * shape_rate for a, b in zip(d_phase, d_speed)]
    accel = [c * p2 + x * pv + e * v2 + a * phase_accel + b * shape_accel
             for a, b, c, x, e in zip(d_phase, d_speed, d_phase2, d_cross, d_speed2)]
    return velocity, accel


def motion_rates_of(reader):
    """A reader's ``motion_rates(v, phase, p', v', p'', v'')``: (angles, velocities, accelerations), `JOINTS` order.

    A reader that has it (`TableReader.motion_rates`, `CompactReader.motion_rates`) reads the three
    lists in one pass; for any other (a table's ``reader()`` with only `TableReader`'s documented
    members) ``motion`` and `target_motion`, which give the same numbers.
    """
    fused = getattr(reader, "motion_rates", None)
    if fused is not None:
        return fused
    motion = reader.motion

    def motion_rates(speed_mps: float, phase: float, phase_rate: float, shape_rate: float, phase_accel: float,
                     shape_accel: float) -> tuple[list, list, list]:
        partials = motion(speed_mps, phase)
        return (partials[0], *target_motion(partials, phase_rate, shape_rate, phase_accel, shape_accel))
    return motion_rates
