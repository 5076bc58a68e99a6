"""The body height behind a plan: given, or derived from a leg length by the model's leg-length rule.

The planner scales by leg length (dynamic similarity); what draws a whole body (the OSI
skeleton, `gaitdata.exports.skeleton`, whose segment lengths are fractions of the height) needs
a height. `body_height_m` gives it: the height asked for, else the height whose leg length by the
model's rule (`GaitModel.leg_length_m`: ratio x height, the ratio by stature for children) is the
leg length asked for, else the one whose leg length is the model's reference for the population.
A derived height is labelled derived in the text returned with it.
"""

from __future__ import annotations

from .request import PlanRequest

__all__ = ["body_height_m", "height_for_leg_length_m"]

#: Heights searched for a leg length, cm (`gaitdata.model.HEIGHT_RANGE_CM`, the heights the model takes).
_SEARCH_CM = (50.0, 250.0)
#: Bisection steps: 200 cm / 2**50, far below any digit written.
_STEPS = 50


def height_for_leg_length_m(model, leg_length_m: float, *, population: str = "adult", model_set: str = "refit",
                            gait: str = "walk") -> float:
    """The height (m) whose leg length by the model's rule is ``leg_length_m`` (m), by bisection.

    The rule (ratio x height, the ratio interpolated by stature) grows with the height, so the
    height is unique.

    Raises
    ------
    InputValueError
        A leg length outside the model's plausible range (`GaitModel.leg_length_m`'s message), or
        one that no height from 50 to 250 cm has.
    """
    from ..errors import InputValueError

    wanted = model.leg_length_m(leg_length_m=leg_length_m)    # checked: the model's message if implausible

    def leg(height_cm: float) -> float:
        return model.leg_length_m(population=population, model_set=model_set, gait=gait, height_cm=height_cm)

    lo, hi = _SEARCH_CM
    if not leg(lo) <= wanted <= leg(hi):
        raise InputValueError(f"leg length {wanted:g} m: no height from {lo:g} to {hi:g} cm has it by the "
                              f"{population} leg-length rule ({leg(lo):.3f} to {leg(hi):.3f} m)")
    for _ in range(_STEPS):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if leg(mid) < wanted else (lo, mid)
    return round(0.5 * (lo + hi) / 100.0, 6)   # to the micrometre: the bisection's last digits are noise


def body_height_m(model, request: PlanRequest | None = None, /, **options) -> tuple[float, str]:
    """(height in m, where it comes from) of the body a request plans (`PlanRequest` and/or its fields).

    The height asked for (``height_cm``); else derived from the leg length asked for
    (``leg_length_m``); else derived from the model's reference leg length for the population.
    """
    request = PlanRequest.of(request, **options)
    if request.height_cm is not None:
        model.leg_length_m(population=request.population, model_set=request.model_set,
                           height_cm=request.height_cm)   # checked as the planner checks it
        return request.height_cm / 100.0, f"{request.height_cm:g} cm as given"
    given = request.leg_length_m is not None
    leg = float(request.leg_length_m if request.leg_length_m is not None
                else model.leg_length_m(population=request.population, model_set=request.model_set))
    height = height_for_leg_length_m(model, leg, population=request.population, model_set=request.model_set)
    what = "the leg length given" if given else f"the model's reference {request.population} leg length"
    return height, (f"{height * 100:.4g} cm, derived: the height whose leg length by the model's rule is {what} "
                    f"({leg:.4g} m)")
