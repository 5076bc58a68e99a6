"""Walking timing: the children's extrema come about 2 % of the cycle later than the adults' (issue 9, item 4).

At equal dimensionless speed, every hip and knee extremum of Schwartz 2008's children comes later
in the cycle than in Schreiber 2019's adults; the package planned walking from the children until
the refit, so its planned timing was late for adults. `timing_offsets_table` measures the offset
per extremum (children - adults, one line in dimensionless speed with a population term, its
standard error cluster-robust by subject / group) and, beside it, the same for the foot off.

Both data sets start the cycle at force-plate contact as far as their records say: Schreiber 2019
at the plate force rising through 20 N (or Zeni 2008 corrected by the trial's plate offset,
data card); the Schwartz 2008 data imported here do not state the event. A start of the cycle
placed early (e.g. a kinematic event: Zeni's heel marker comes 41 ms before the plate in
Schreiber's trials) would move every later event of the cycle, foot off included, by the same
amount; the children's foot off is not shifted so (+0.3 +- 1.0 % against +2.3 % for the extrema),
so an event definition is unlikely to explain the offset, though with five groups read to 1 % it
cannot be excluded. The refit therefore fits adult timing to adults (the population term or pooling
chosen by leave-one-adult-out error, `gaitdata.pipeline.models.adult_walking`) and keeps the
children's own timing for children.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ...scaling import G_MPS2
from ..fitting import cluster_covariance, design_matrix
from ..models.adult_walking import extrema_points
from ..sources import schreiber2019, schwartz2008
from ._shared import TIMINGS
from .findings import Finding

__all__ = ["timing_offsets_table", "timing_findings"]


def _offset(x, y, units, other) -> tuple[float, float]:
    design = design_matrix(x, 1, other)
    coefficients, *_ = np.linalg.lstsq(design, y, rcond=None)
    covariance = cluster_covariance(design, y - design @ coefficients, units)
    return float(coefficients[-1]), float(np.sqrt(covariance[-1, -1]))


def _foot_off_points() -> pd.DataFrame:
    adults = schreiber2019.stride_parameters()
    measured = schreiber2019.subjects().set_index("subject")["leg_length_m"]
    leg = adults["subject"].map(measured).to_numpy(float)  # each walker's own (measured) leg length
    dims = schwartz2008.dimensionless_parameters()
    hat = dims[dims["quantity"] == "dimensionless_speed"].set_index("speed_group")["mean"]
    events = schwartz2008.cycle_events().pivot(index="speed_group", columns="event", values="mean_pct")
    order = list(schwartz2008.SPEED_GROUPS)
    return pd.concat([
        pd.DataFrame({"unit": adults["subject"], "child": 0.0, "speed_hat": adults["speed_mps"] / np.sqrt(G_MPS2 * leg),
                      "foot_off_pct": adults["stance_pct"]}),
        pd.DataFrame({"unit": order, "child": 1.0, "speed_hat": hat.loc[order].to_numpy(float),
                      "foot_off_pct": events.loc[order, "foot_off"].to_numpy(float)}),
    ], ignore_index=True)


def timing_offsets_table() -> pd.DataFrame:
    """Children (Schwartz 2008) minus adults (Schreiber 2019) at equal dimensionless speed, % cycle.

    Returns
    -------
    pandas.DataFrame
        One row per timing (every extremum and ``foot_off_pct``): ``offset_pct`` and
        ``offset_se_pct`` (a line in dimensionless speed plus a population term; standard error
        cluster-robust by subject and group).
    """
    points = extrema_points()
    rows = []
    for name in TIMINGS:
        offset, se = _offset(points["speed_hat"], points[name], points["unit"], points["child"].astype(float))
        rows.append({"parameter": name, "offset_pct": offset, "offset_se_pct": se})
    feet = _foot_off_points()
    offset, se = _offset(feet["speed_hat"], feet["foot_off_pct"], feet["unit"], feet["child"])
    rows.append({"parameter": "foot_off_pct", "offset_pct": offset, "offset_se_pct": se})
    return pd.DataFrame(rows)


def timing_findings(offsets: pd.DataFrame) -> list[Finding]:
    """``timing.walking.children_later_than_adults`` (info: a stated difference, handled by the refit)."""
    extrema = offsets[offsets["parameter"] != "foot_off_pct"]
    foot = offsets[offsets["parameter"] == "foot_off_pct"].iloc[0]
    return [Finding(
        "timing.walking.children_later_than_adults", "info", "refit / walking timing",
        f"at equal dimensionless speed every extremum of Schwartz 2008's children comes later than in Schreiber "
        f"2019's adults (mean {extrema['offset_pct'].mean():+.1f} % cycle) while their foot off moves "
        f"{foot['offset_pct']:+.1f} +- {foot['offset_se_pct']:.1f} %: a cycle started early (an event definition) "
        "would move foot off as much, so that is unlikely though not excluded; the refit fits adult timing to "
        "adults and keeps the children's for children",
        "; ".join(f"{r.parameter}: {r.offset_pct:+.2f} +- {r.offset_se_pct:.2f} %"
                  for r in offsets.itertuples(index=False))
        + " (children - adults, line in dimensionless speed + population term, SE cluster-robust by subject/group)",
        "Schwartz 2008; Schreiber 2019")]
