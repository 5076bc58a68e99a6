"""What is to be planned, in one object: `PlanRequest` (the options of `plan_trajectory`).

The command line builds one `PlanRequest` from its arguments and hands it on; the planner
(`plan_trajectory`, `SetpointStream`, `plan_cycle`), the motion services (`motor_sizing`,
`fit_to_limits`, `motor_requirements_vs_speed`, `plan_safe_stop`, `safe_stop_at`), the scenarios
(`gaitdata.scenarios.run_preset`, `Preset.plan_request`) and the controller (`GaitController`)
take it as ``request=``. Every one of them still takes the options as keywords
(``population="child"``, ...): keywords replace the request's fields (`PlanRequest.of`), so the
old calls work unchanged.

The values are checked where they are used (the planner's messages name the option and what is
valid), not here: a request is only what was asked.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

__all__ = ["PlanRequest", "PLAN_OPTIONS", "GRID_OPTIONS"]


@dataclass(frozen=True)
class PlanRequest:
    """The options of a plan: who walks, how, and how the setpoints are shaped.

    Attributes
    ----------
    population : {"adult", "child"}
        As `GaitModel.params`.
    gait : {"auto", "walk", "run"}
        As `GaitModel.params` (``"auto"``: walk below the top of the walking domain, run above).
    height_cm, leg_length_m : float, optional
        Body size, cm or m (dynamic-similarity scaling, as `GaitModel.params`).
    model_set : {"refit", "yi2013"}
        The model set (`GaitModel.params`' ``model``).
    extrapolate : bool
        Evaluate beyond the domains, as `GaitModel.params` does (up to `planner.MAX_EXTRAPOLATION`).
    method : {"template", "smootherstep", "linear"}
        How a joint moves between its control points (`gaitdata.trajectory`).
    templates : TemplateLibrary, optional
        The shapes' templates; default those of the model's coefficient file.
    shoulder_factor : float
        Scales the arm swing, 0 - `MAX_SHOULDER_FACTOR` (default 1.0).
    shoulder : {"data", "paper"}
        The shoulder rule: the measured arm swing (default) or Yi et al. 2013's opposite hip.
    start_phase : float
        Right-leg phase at ``t = 0``, cycles (0 = right heel contact).
    lead : {"left", "right"}, optional
        The leg that swings first from ``t = 0`` (not with a ``start_phase`` other than 0).
    cadence_factor, amplitude_factor : float
        In (0, 1]: the stride frequency, and the angles about the standing pose, times this.
    shapes : {"exact", "grid"}
        How the shapes are evaluated at the samples of a changing speed: exactly (default), or read
        from (speed, phase) grids sampled once, within 0.05 deg (`gaitdata.trajectory.shape_grid`).
    band_window : {"centred", "causal"}
        How a fast crossing of the walk -> run band changes style: ``"centred"`` (default) the run weight
        averaged over a stride centred on each sample (`gaitdata.trajectory.transition`, which looks half a
        stride ahead); ``"causal"`` what `GaitController` does online, the model read at the controller's
        read speed (`gaitdata.trajectory.band_slew`) and the phase at its stride rule.
    """

    population: str = "adult"
    gait: str = "auto"
    height_cm: float | None = None
    leg_length_m: float | None = None
    model_set: str = "refit"
    extrapolate: bool = False
    method: str = "template"
    templates: object = None
    shoulder_factor: float = 1.0
    shoulder: str = "data"
    start_phase: float = 0.0
    lead: str | None = None
    cadence_factor: float = 1.0
    amplitude_factor: float = 1.0
    shapes: str = "exact"
    band_window: str = "centred"

    @classmethod
    def of(cls, request: PlanRequest | None = None, /, **options: Any) -> PlanRequest:
        """``request`` (default: every default) with the keyword ``options`` replacing its fields.

        Raises
        ------
        TypeError
            A keyword that is no field (as a function given an unexpected keyword raises), or a
            ``request`` that is not a `PlanRequest`.
        """
        unknown = sorted(set(options) - set(PLAN_OPTIONS))
        if unknown:
            raise TypeError(f"unexpected plan option(s) {', '.join(map(repr, unknown))}; the options are "
                            + ", ".join(PLAN_OPTIONS))
        if request is None:
            return cls(**options)
        if not isinstance(request, PlanRequest):
            raise TypeError(f"request must be a PlanRequest, not {type(request).__name__}")
        return dataclasses.replace(request, **options) if options else request

    def replace(self, **changes: Any) -> PlanRequest:
        """A copy with ``changes`` (fields) replaced."""
        return PlanRequest.of(self, **changes)

    def options(self) -> dict[str, Any]:
        """Every field as a keyword of the option-taking functions (``plan_trajectory(..., **r.options())``)."""
        return {name: getattr(self, name) for name in PLAN_OPTIONS}

    def grid_options(self) -> dict[str, Any]:
        """The fields the speed grid depends on: `plan_speed_grid`'s keywords."""
        return {name: getattr(self, name) for name in GRID_OPTIONS}


#: Every field of `PlanRequest`, in order: the plan options each option-taking function accepts.
PLAN_OPTIONS = tuple(f.name for f in dataclasses.fields(PlanRequest))
#: The fields `plan_speed_grid` takes (the rest shape the samples, not the grid).
GRID_OPTIONS = ("population", "gait", "height_cm", "leg_length_m", "model_set", "method", "templates", "extrapolate")

