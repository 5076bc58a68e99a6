"""Validation: the refit set against every measured data set, one subject (or group) held out at a time.

Run: ``.venv/bin/python benchmarks/validation.py [--datasets schreiber2019 ...] [--details FILE.csv]``
from the repository root (one coefficient document per held-out unit, each recomputing only the fits of
the unit's study: `gaitdata.pipeline.validation.incremental`).

For each data set of `gaitdata.pipeline.validation.DATASETS` and each of its subjects (groups for the
group-mean sets) the document is rebuilt without that unit and asked at the unit's own speed and
size; the table pools the held-out units per quantity: ``rms_error`` against ``tolerance_sd`` (the
RMS of one between-subject SD of the same quantity, from the data; how per data set is printed
below the table). ``within`` is ``rms_error <= tolerance_sd``; ``share_within`` the share of units
within their own SD. The right model, fitted with p coefficients to G other subjects, still scores
``ratio`` about ``floor`` = sqrt(1 + p / G) (1.06-1.22 here) and ``share_within`` about 0.68: the
subjects' own spread is the floor (``within_floor``: ratio <= floor). Whole cycles: RMSE of the planned
against the measured cycle with no shift (``cycle_rmse``) and after the best circular shift
(``cycle_rmse_best_shift``; ``mean_shift_pct`` > 0: the plan is late). Step length and frequency of
Schwartz 2008 are compared dimensionless (s / L, f sqrt(L / g)); % cycle errors are circular.

Interval coverage (`gaitdata.pipeline.validation.coverage_table`): per data set and population, the
share of held-out values inside the 95 % prediction interval for a new person that the held-out
model gives (a held-out group counts the share of its people inside, from its published mean and
SD); target 90-99 % each (narrower is overconfident, wider says less than the data allow).

Then the body checks (`gaitdata.pipeline.validation.body_checks`) for the adult (169 cm) and the
child (108 cm) at 0.8, 1.39 and 2.0 m/s, and the same checks on the measured curves
(`measured_body_checks`): what real people give with this two-segment geometry. Targets (issue 9): every
comparison within 1 SD; shoulder
cycle RMSE <= 5 deg walking; stance-foot drift within +-5 % of the speed; implied / model step
length 0.95-1.05.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from gaitdata.pipeline import validation  # noqa: E402

DRIFT_TARGET_PCT = 5.0
STEP_RATIO_TARGET = (0.95, 1.05)
SHOULDER_WALK_TARGET_DEG = 5.0


def _print_table(frame: pd.DataFrame, floats: str = "{:.3g}") -> None:
    with pd.option_context("display.max_rows", None, "display.max_columns", None, "display.width", 200,
                           "display.float_format", floats.format):
        print(frame.to_string(index=False))


def _misses(summary: pd.DataFrame, body: pd.DataFrame) -> list[str]:
    out = [f"{r.dataset} {r.quantity} ({r.kind}): RMS error {r.rms_error:.3g} > 1 SD {r.tolerance_sd:.3g} "
           f"(x{r.ratio:.2f}, n {r.n}; floor x{r.floor:.2f}" + ("" if r.within_floor else ", BEYOND the floor") + ")"
           for r in summary[~summary["within"]].itertuples(index=False)]
    walk_shoulder = summary[(summary["quantity"] == "shoulder_cycle") & (summary["kind"] == "cycle_rmse")
                            & (summary["dataset"] == "schreiber2019")]
    for r in walk_shoulder.itertuples(index=False):
        if r.rms_error > SHOULDER_WALK_TARGET_DEG:
            out.append(f"shoulder cycle RMSE walking {r.rms_error:.2f} deg > {SHOULDER_WALK_TARGET_DEG:g} deg")
    for r in body.itertuples(index=False):
        if abs(r.drift_pct_of_speed) > DRIFT_TARGET_PCT:
            out.append(f"{r.population} {r.speed_mps:g} m/s ({r.gait}): stance-foot drift "
                       f"{r.drift_pct_of_speed:+.1f} % of the speed (target +-{DRIFT_TARGET_PCT:g} %)")
        if r.gait == "walk" and not STEP_RATIO_TARGET[0] <= r.implied_to_model <= STEP_RATIO_TARGET[1]:
            out.append(f"{r.population} {r.speed_mps:g} m/s ({r.gait}): implied / model step length "
                       f"{r.implied_to_model:.3f} (target {STEP_RATIO_TARGET[0]}-{STEP_RATIO_TARGET[1]})")
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", nargs="*", choices=list(validation.DATASETS), default=None)
    parser.add_argument("--details", type=Path, help="write every per-unit comparison to this CSV")
    args = parser.parse_args(argv)
    start, cpu = time.perf_counter(), time.process_time()
    rows = validation.validation_rows(args.datasets, progress=lambda text: print(f"  {text}", file=sys.stderr))
    cpu = time.process_time() - cpu  # the held-out rebuilds and comparisons (CPU: the machine may be shared)
    if args.details:
        rows.to_csv(args.details, index=False)
    summary = validation.summary_table(rows)
    body = validation.body_checks()
    print(f"# gaitdata validation, {platform.python_version()} on {platform.machine()}, "
          f"{time.perf_counter() - start:.0f} s ({cpu:.1f} CPU-s for the held-out rows)")
    print("\n## Leave one subject (group) out: RMS error of the held-out units vs 1 between-subject SD\n")
    _print_table(summary.drop(columns=["kind"]).assign(quantity=summary["quantity"] + np.where(
        summary["kind"] == "cycle_rmse_best_shift", " (best shift)", "")))
    refused = validation.refused_units(rows)
    print(f"\n{len(refused)} held-out unit(s) not scored (their held-out model refuses the speed):")
    for r in refused.itertuples(index=False):
        print(f"  - {r.dataset} {r.unit} ({r.population} {r.gait}) at {r.speed_mps:.4f} m/s: {r.reason}")
    coverage = validation.coverage_table(rows)
    lo, hi = validation.COVERAGE_TARGET
    print(f"\n## Coverage of the 95 % prediction intervals for a new person (target {lo:.0%}-{hi:.0%} each)\n")
    _print_table(coverage)
    print("\nTolerance (1 between-subject SD) per data set:")
    for name, (population, gait, unit, rule) in validation.DATASETS.items():
        print(f"  {name} ({population} {gait}; held out: {unit}): {rule}")
    print("\n## Body checks (thigh 0.245 H, shank 0.246 H)\n")
    _print_table(body)
    measured = validation.measured_body_checks()
    print("\nThe same checks on the measured curves (each subject's own height, speed, step; Schwartz for the "
          "108 cm child):\n")
    _print_table(measured.groupby("dataset")[["drift_pct_of_speed", "implied_to_model",
                                              "min_swing_ankle_above_stance_ankle_mm"]]
                 .agg(["mean", "std", "min", "max"]).reset_index())
    physical = validation.physical_checks()
    print(f"\n## Physical checks of the refit over each gait's domain (reference bodies; step length x frequency "
          f"within {validation.PHYSICAL_PRODUCT_TOLERANCE:.0%} of the speed, extrema and timings in order)\n")
    _print_table(physical)
    misses = _misses(summary, body) + [
        f"physical: {r.population} {r.gait}: " + ", ".join(name for name in ("product_within", "knee_order",
                                                                             "hip_order", "timing_order")
                                                             if not getattr(r, name))
        for r in physical.itertuples(index=False)
        if not (r.product_within and r.knee_order and r.hip_order and r.timing_order)] + [
        f"{r.dataset} ({r.population}): 95 % interval coverage {r.coverage:.1%} (target {lo:.0%}-{hi:.0%}, n {r.n})"
        for r in coverage[~coverage["within_target"]].itertuples(index=False)]
    print(f"\n## Summary\n\n{int(summary['within'].sum())} of {len(summary)} pooled comparisons within 1 SD, "
          f"{int(summary['within_floor'].sum())} within 1 SD x the floor sqrt(1 + p / G) a right model reaches; "
          f"interval coverage within {lo:.0%}-{hi:.0%} for {int(coverage['within_target'].sum())} of {len(coverage)} "
          "data sets; "
          f"{len(misses)} misses (of 1 SD, and of the body targets):")
    for line in misses:
        print(f"  - {line}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
