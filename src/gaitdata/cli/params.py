"""``gaitdata params``: gait parameters at a speed."""

from __future__ import annotations

import json

from ._args import add_body_size, add_speed, load_model, speed_from_args
from ._warnings import flush

__all__ = ["add_command"]


def add_command(subparsers) -> None:
    """Register ``gaitdata params``."""
    p = subparsers.add_parser("params", help="gait parameters at a speed")
    add_speed(p)
    add_body_size(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    """Print the parameters (a table, or JSON with ``--json``)."""
    speed = speed_from_args(args)
    model = load_model(args)
    result = model.params(speed, population=args.population, gait=args.gait, model_set=args.model_set,
                          height_cm=args.height_cm, leg_length_m=args.leg_length_m, extrapolate=args.extrapolate)
    flush()
    if args.json:
        payload = result.to_dict()
        payload["coefficients_values_version"] = model.values_version
        payload["coefficients_content_sha256"] = model.content_sha256
        if model.values_note:
            payload["coefficients_values_note"] = model.values_note
        print(json.dumps(payload, indent=2, sort_keys=True, ensure_ascii=False))
        return 0
    weight = float(result.run_weight)
    blend = f" (the planner's walk -> run blend, run weight {weight:.3f})" if 0.0 < weight < 1.0 else ""
    print(f"{result.model_set} {result.population} {result.gait}{blend} at {speed:.6g} m/s "
          f"({speed * 3.6:.6g} km/h), leg length {result.leg_length_m:.3f} m"
          + (" [EXTRAPOLATED]" if result.extrapolated else ""))
    width = max(len(k) for k in result)
    footnotes: dict[str, int] = {}
    intervals = result.prediction_intervals
    if intervals:
        print(f"  {'':<{width}}  {'value':>10} {'unit':<9} {'95 % prediction interval':<24}")
    for name in result:
        origin = result.provenance[name]
        mark = "" if origin == result.model_set else f"[{footnotes.setdefault(origin, len(footnotes) + 1)}]"
        band = f"{intervals[name][0]:10.4f} .. {intervals[name][1]:<10.4f}" if name in intervals else ""
        band = f"{band:<24} " if intervals else ""
        print(f"  {name:<{width}}  {result[name]:10.4f} {result.units[name]:<9} {band}{mark}".rstrip())
    for origin, index in footnotes.items():
        print(f"  [{index}] {origin}")
    return 0
