"""Claims of the paper's text checked against the measured curves.

* ``claims.hip_reversal_at_heel_contact_and_heel_off``: Section 3.1 says "The angular velocity of
  the hip changes the direction only at heel contact location and the heel off location" (Figure
  3: maximum flexion at heel contact, maximum extension at heel off), which is what a controller
  built on it would synchronise the hip's reversals with. Every measured thigh-to-vertical curve
  (Schwartz 2008's five speed groups, children; Schreiber 2019's 18 adult walking curves; Hamner &
  Delp 2013's 20 running curves, original inverse kinematics) is searched for the points where
  its angular velocity changes sign (`hip_reversals_table`): when they happen against heel contact
  (0 % cycle) and foot off (the stance leg's toe off: Schwartz's group event, each subject's
  stance %), and whether there are more than two. Heel off itself (the heel leaving the ground
  before the toe) is in none of these data: the extension reversal is set against foot off,
  which heel off precedes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..extrema import hip_extrema, unwrap_extrema
from ..measured import subject_curves, walking_curves
from ..sources import schwartz2008
from ._shared import fmt
from .findings import Finding

__all__ = ["REVERSAL_MIN_DEG", "TIMING_TOLERANCE_PCT", "hip_reversals_table", "claim_findings"]

#: Smallest angle change (deg) between two reversals for both to count (a sample-to-sample wiggle does not).
REVERSAL_MIN_DEG = 0.5
#: Timing tolerance of the audit, % cycle (as Table 1's timings are judged).
TIMING_TOLERANCE_PCT = 4.0


def _reversals(pct: np.ndarray, angle: np.ndarray) -> list[tuple[float, float]]:
    """The (pct, deg) where a periodic curve's velocity changes sign, wiggles under `REVERSAL_MIN_DEG` merged."""
    if np.isclose(pct[-1] - pct[0], 100.0):
        pct, angle = pct[:-1], angle[:-1]
    n = angle.size
    slope = np.sign(np.diff(np.concatenate([angle, angle[:1]])))
    turns = [i for i in range(n) if slope[i - 1] != slope[i] and slope[i] != 0]
    points = [(float(pct[i % n]), float(angle[i % n])) for i in turns]
    merged = True
    while merged and len(points) > 2:  # drop the smallest swing (two reversals) until every swing counts
        swings = [abs(points[(k + 1) % len(points)][1] - points[k][1]) for k in range(len(points))]
        k = int(np.argmin(swings))
        merged = swings[k] < REVERSAL_MIN_DEG
        if merged:
            del points[max(k, (k + 1) % len(points))], points[min(k, (k + 1) % len(points))]
    return points


def _curves() -> list[dict]:
    """Every measured thigh curve with its foot-off % cycle: Schwartz groups, Schreiber and Hamner subjects."""
    events = schwartz2008.cycle_events().set_index(["speed_group", "event"])["mean_pct"]
    out = [{"dataset": "schwartz2008", "unit": c.speed_group, "gait": "walk", "pct": c.cycle_pct, "deg": c.thigh_deg,
            "foot_off_pct": float(events.loc[(c.speed_group, "foot_off")])} for c in walking_curves()]
    for source, gait in (("schreiber2019", "walk"), ("hamner2013_ik", "run")):
        out += [{"dataset": source, "unit": f"{c.subject} {c.condition}", "gait": gait, "pct": c.cycle_pct,
                 "deg": c.thigh_deg, "foot_off_pct": float(c.steps["stance_pct"])} for c in subject_curves(source)]
    return out


def hip_reversals_table() -> pd.DataFrame:
    """One row per measured thigh curve: its reversals against heel contact and foot off.

    Returns
    -------
    pandas.DataFrame
        ``dataset``, ``unit``, ``gait``, ``n_reversals`` (swings of at least `REVERSAL_MIN_DEG`),
        ``flexion_pct`` / ``extension_pct`` (the largest flexion and extension, `hip_extrema`),
        ``flexion_before_contact_pct`` (100 - flexion, % cycle before the next heel contact; negative
        just after it), ``foot_off_pct`` and ``extension_before_foot_off_pct``.
    """
    rows = []
    for c in _curves():
        found = unwrap_extrema(hip_extrema(c["pct"], c["deg"]))    # flexion after extension (may pass 100 %)
        flexion, extension = found["hip_flexion_pct"], found["hip_extension_pct"]
        before = (100.0 - flexion + 50.0) % 100.0 - 50.0
        rows.append({"dataset": c["dataset"], "unit": c["unit"], "gait": c["gait"],
                     "n_reversals": len(_reversals(np.asarray(c["pct"]), np.asarray(c["deg"]))),
                     "flexion_pct": flexion, "extension_pct": extension, "flexion_before_contact_pct": before,
                     "foot_off_pct": c["foot_off_pct"], "extension_before_foot_off_pct": c["foot_off_pct"] - extension})
    return pd.DataFrame(rows)


def _range(values) -> str:
    values = np.asarray(values, dtype=float)
    return f"{fmt(values.min())}..{fmt(values.max())}"


def claim_findings(table: pd.DataFrame | None = None) -> list[Finding]:
    """``claims.hip_reversal_at_heel_contact_and_heel_off`` (a statement of the text, graded warning when contradicted).

    Contradicted where the flexion reversal lies more than `TIMING_TOLERANCE_PCT` before heel contact
    in most curves, or most curves reverse more than twice.
    """
    table = hip_reversals_table() if table is None else table
    parts = []
    for (dataset, gait), d in table.groupby(["dataset", "gait"], sort=False):
        extra = int((d["n_reversals"] > 2).sum())
        parts.append(f"{dataset} ({gait}, {len(d)} curves): maximum flexion at {_range(d['flexion_pct'])} %, "
                     f"{_range(d['flexion_before_contact_pct'])} % before heel contact; maximum extension at "
                     f"{_range(d['extension_pct'])} %, {_range(d['extension_before_foot_off_pct'])} % before foot off "
                     f"({_range(d['foot_off_pct'])} %); {extra} of {len(d)} reverse more than twice (a swing of "
                     f">= {REVERSAL_MIN_DEG:g} deg)")
    early = float((table["flexion_before_contact_pct"].abs() > TIMING_TOLERANCE_PCT).mean())
    more = float((table["n_reversals"] > 2).mean())
    contradicted = early > 0.5 or more > 0.5
    return [Finding(
        "claims.hip_reversal_at_heel_contact_and_heel_off", "warning" if contradicted else "info",
        "Section 3.1 / Figure 3 (hip)",
        ("the text's claim that the hip reverses 'only at heel contact ... and the heel off' is contradicted by the "
         f"measured thighs: in {early:.0%} of {len(table)} curves the flexion reversal lies more than "
         f"{TIMING_TOLERANCE_PCT:g} % cycle before heel contact, and {more:.0%} reverse more than twice; the tables "
         "time the hip by its extrema, not by these events (a statement of the text: warning by the severity scale)")
        if contradicted else "the measured thighs reverse at heel contact and near heel off, as the text says",
        "; ".join(parts) + "; heel off is not in these data: foot off (toe off), which it precedes, is the event shown",
        "Schwartz 2008 (hip flexion - pelvic tilt, derived); Schreiber 2019; Hamner 2013 (original IK)")]
