"""What Table 1's walking equations rest on, and the knee assumption the paper plans walking with.

Two findings (issue 9, item 6):

* ``domains.table1.cycle_pct_reads``: Table 1's % cycle equations were fitted to values read from
  [18] at 1.2 m/s (walking) and 3.2, 3.9 (and 9) m/s (running): as walking equations they rest on
  ONE walking read. Their slope with speed inside walking (at 1.2 m/s) is set against the slope
  of the adults' measured timing (the refit's adult walking curves, Schreiber 2019).
* ``assumptions.table1.knee_zero_at_contact_and_heel_off``: with Table 1's knee RANGES the
  planner takes the knee as straight (0 deg) at heel contact and at heel off (Section 3.1); the
  measured knee at heel contact (0 % cycle) and its stance minimum (the knee around heel off) are
  not 0.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ...scaling import G_MPS2, polyval
from ..measured import subject_curves, subject_extrema, walking_curves
from ..models import published
from ..models.adult_walking import fit_adult_walking
from ..models.reference import adult_leg_length_m
from ._shared import TIMINGS, WALK_CHECK_SPEED_MPS, published_equation
from .findings import Finding

__all__ = ["cycle_pct_slope_table", "knee_at_events_table", "domain_findings"]


def cycle_pct_slope_table(eqs: pd.DataFrame) -> pd.DataFrame:
    """Per Table 1 % cycle equation: its reads, and its slope at 1.2 m/s against the adults' measured slope.

    Returns
    -------
    pandas.DataFrame
        ``parameter``, ``read_speeds_mps``, ``walking_reads``, ``published_slope_pct_per_mps`` (the
        equation's derivative at 1.2 m/s), ``measured_slope_pct_per_mps`` (the adult refit's, at
        the 169 cm reference body), ``ratio`` (published / measured).
    """
    fits = fit_adult_walking()
    leg = adult_leg_length_m()
    dhat_dv = 1.0 / math.sqrt(G_MPS2 * leg)
    hat = WALK_CHECK_SPEED_MPS * dhat_dv
    rows = []
    for name in TIMINGS:
        row = published_equation(eqs, 1, name)
        slope = polyval(np.polynomial.polynomial.polyder(row.coefficients_mps), WALK_CHECK_SPEED_MPS)
        fit = fits[name].fit
        measured = polyval(np.polynomial.polynomial.polyder(fit.coefficients), hat) * dhat_dv
        speeds = published.READ_SPEEDS_MPS[(1, name)]
        rows.append({"parameter": name, "read_speeds_mps": ", ".join(f"{v:g}" for v in speeds),
                     "walking_reads": sum(v <= 2.4 for v in speeds),
                     "published_slope_pct_per_mps": float(slope), "measured_slope_pct_per_mps": float(measured),
                     "ratio": float(slope / measured) if measured else float("nan")})
    return pd.DataFrame(rows)


def knee_at_events_table() -> pd.DataFrame:
    """The measured knee at heel contact (0 %) and its stance minimum (around heel off), deg.

    Returns
    -------
    pandas.DataFrame
        One row per data set and speed (Schreiber conditions C4/C5 over subjects: mean and SD;
        Schwartz 2008 groups: the group-mean curve): ``knee_at_contact_deg``,
        ``knee_stance_minimum_deg`` (the knee stance extension), and their SDs where subjects exist.
    """
    rows = []
    schreiber = subject_extrema("schreiber2019")
    at_contact = {(c.subject, c.condition): float(c.knee_deg[0]) for c in subject_curves("schreiber2019")}
    schreiber["knee_at_contact_deg"] = [at_contact[(s, c)]
                                        for s, c in zip(schreiber["subject"], schreiber["condition"])]
    for condition, d in schreiber.groupby("condition"):
        rows.append({"dataset": "schreiber2019", "speed": condition, "n": int(len(d)),
                     "knee_at_contact_deg": float(d["knee_at_contact_deg"].mean()),
                     "knee_at_contact_sd_deg": float(d["knee_at_contact_deg"].std(ddof=1)),
                     "knee_stance_minimum_deg": float(d["knee_stance_extension_deg"].mean()),
                     "knee_stance_minimum_sd_deg": float(d["knee_stance_extension_deg"].std(ddof=1))})
    for curves in walking_curves():
        rows.append({"dataset": "schwartz2008", "speed": curves.speed_group, "n": np.nan,
                     "knee_at_contact_deg": float(curves.knee_deg[0]), "knee_at_contact_sd_deg": np.nan,
                     "knee_stance_minimum_deg": float(np.min(curves.knee_deg[5:30])),
                     "knee_stance_minimum_sd_deg": np.nan})
    return pd.DataFrame(rows)


def domain_findings(eqs: pd.DataFrame, *, slopes: pd.DataFrame | None = None,
                    knee: pd.DataFrame | None = None) -> list[Finding]:
    """``domains.table1.cycle_pct_reads`` and ``assumptions.table1.knee_zero_at_contact_and_heel_off``.

    Parameters
    ----------
    eqs : pandas.DataFrame
        The published equations (`gaitdata.pipeline.audit._shared.equations`).
    slopes, knee : pandas.DataFrame, optional
        `cycle_pct_slope_table` ``(eqs)`` and `knee_at_events_table` ``()`` when the caller has them
        (the audit shows both as evidence; computed here otherwise).
    """
    slopes = cycle_pct_slope_table(eqs) if slopes is None else slopes
    knee = knee_at_events_table() if knee is None else knee
    names = ", ".join(slopes["parameter"])
    reads = Finding(
        "domains.table1.cycle_pct_reads", "warning", f"Table 1 / {names}",
        "Table 1's % cycle equations were fitted to one walking read (1.2 m/s) and two or three running reads "
        "of [18]: inside walking they rest on a single point, and their slope with speed there is not the "
        "measured one (x = published / measured slope; the stance rows as printed, their labels swapped)",
        "; ".join(f"{r.parameter}: reads at {r.read_speeds_mps} m/s, "
                  f"slope at 1.2 m/s {r.published_slope_pct_per_mps:+.1f} "
                  f"vs adults measured {r.measured_slope_pct_per_mps:+.1f} %/(m/s) (x{r.ratio:.1f})"
                  for r in slopes.itertuples(index=False)),
        "yi2013 (reads recovered from the printed coefficients); Schreiber 2019 (adult refit)")
    adults = knee[knee["dataset"] == "schreiber2019"]
    children = knee[knee["dataset"] == "schwartz2008"]
    knee_zero = Finding(
        "assumptions.table1.knee_zero_at_contact_and_heel_off", "warning",
        "Table 1 / knee_stance_range_deg, knee_swing_range_deg",
        "with Table 1's knee ranges the walking knee is planned straight (0 deg) at heel contact and at heel off "
        "(the paper's assumption, Section 3.1); measured knees are flexed at heel contact, and the stance minimum "
        "(around heel off) is near 0 for adults but not for every children's group",
        "; ".join(f"Schreiber {r.speed} ({r.n:.0f} adults): at heel contact {r.knee_at_contact_deg:.1f} +- "
                  f"{r.knee_at_contact_sd_deg:.1f} deg, stance minimum {r.knee_stance_minimum_deg:.1f} +- "
                  f"{r.knee_stance_minimum_sd_deg:.1f} deg" for r in adults.itertuples(index=False))
        + "; Schwartz 2008 group means: at contact "
        + f"{children['knee_at_contact_deg'].min():.1f}-{children['knee_at_contact_deg'].max():.1f} deg, "
          "stance minimum "
        + f"{children['knee_stance_minimum_deg'].min():.1f}-{children['knee_stance_minimum_deg'].max():.1f} deg",
        "yi2013 Section 3.1; Schreiber 2019; Schwartz 2008")
    return [reads, knee_zero]
