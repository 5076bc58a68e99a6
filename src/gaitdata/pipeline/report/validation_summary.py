"""The validation section of ``index.html`` and ``build/tables/validation_summary.csv``.

Computed while the report is written, by the package's own benchmark functions
(`gaitdata.pipeline.validation.validation_rows` and `summary_table`, what ``benchmarks/validation.py``
prints): the refit set against every measured data set, one subject (or group) held out at a
time, pooled per data set, quantity and kind of comparison.
"""

from __future__ import annotations

import html
from pathlib import Path

__all__ = ["TABLE_NAME", "COLUMNS", "DIMENSIONLESS_NAMES", "compute", "dimensionless_names", "section"]

TABLE_NAME = "validation_summary"
#: Columns of the CSV and the page, in order (the summary's own names; units in the dictionary).
COLUMNS = ("dataset", "quantity", "kind", "n", "bias", "rms_error", "tolerance_sd", "ratio", "share_within",
           "within", "floor", "within_floor", "mean_shift_pct")
_E = html.escape


def compute(build: Path, *, datasets=None):
    """Run the leave-one-out validation, write ``tables/validation_summary.csv``; return (frame, error text).

    ``datasets``: keys of `gaitdata.pipeline.validation.DATASETS` (default all; one coefficient
    document per held-out unit, each recomputing only its study's fits: about as long as the rest of
    ``gaitdata reproduce``).

    A failure of the validation code is returned as its one-line text (the page shows it) rather
    than stopping the report; the report test requires the table.
    """
    from .. import validation
    from .figures.style import save_table

    try:
        summary = validation.summary_table(validation.validation_rows(datasets))
    except Exception as exc:  # noqa: BLE001 - shown on the page and required by the report test
        return None, f"{type(exc).__name__}: {exc}"
    refused = summary.attrs.get("refused")
    summary = dimensionless_names(summary[list(COLUMNS)])
    summary.attrs["refused"] = refused
    save_table(summary, TABLE_NAME, directory=Path(build) / "tables")
    return summary, None


#: The name of a step quantity compared in dimensionless form (Hof 1996: s / L, f sqrt(L / g)).
DIMENSIONLESS_NAMES = {"step_length_m": "step_length_hat", "step_frequency_steps_per_s": "step_frequency_hat"}


def dimensionless_names(summary):
    """The summary with the step rows of data sets compared dimensionless named so (``step_length_hat``, ...).

    Which data sets: those whose held-out units are compared in dimensionless steps
    (`gaitdata.pipeline.validation.units.Unit.dimensionless_steps`; Schwartz 2008's groups).
    """
    from ..validation.units import units

    dimensionless = {name for name in set(summary["dataset"]) if any(u.dimensionless_steps for u in units(name))}
    rows = summary["dataset"].isin(dimensionless)
    out = summary.copy()
    out.loc[rows, "quantity"] = out.loc[rows, "quantity"].replace(DIMENSIONLESS_NAMES)
    return out


def _cell(value) -> str:
    if isinstance(value, (bool,)) or str(value) in ("True", "False"):
        return _E(str(value))
    try:
        number = float(value)
    except (TypeError, ValueError):
        return _E(str(value))
    return "" if number != number else _E(f"{number:.3g}")


def section(summary, error: str | None) -> list[str]:
    """The index's section: caption, per-data-set counts and the whole table."""
    from .. import validation

    parts = ["<h2 id='validation'>Validation: the refit against held-out subjects</h2>"]
    if summary is None:
        return parts + [f"<p class='check-bad'>The validation did not run in this build: {_E(error or '')}</p>"]
    sets = "; ".join(f"<b>{_E(name)}</b> ({_E(pop)} {_E(gait)}; held out: {_E(unit)}; 1 SD = {_E(rule)})"
                     for name, (pop, gait, unit, rule) in validation.DATASETS.items()
                     if name in set(summary["dataset"]))
    within, floor = int(summary["within"].sum()), int(summary["within_floor"].sum())
    parts.append(
        f"<p>The <i>refit</i> model set, rebuilt from the data without one subject (or group) at a time and "
        f"asked at that unit's own speed and size; the held-out units' errors pooled per data set, quantity "
        f"and kind (value; whole cycle RMSE, without and with the best circular shift). <b>{within} of "
        f"{len(summary)}</b> pooled comparisons have an RMS error within 1 between-subject SD "
        f"(<code>within</code>: rms_error &le; tolerance_sd); <b>{floor}</b> within 1 SD x the floor "
        "sqrt(1 + p / G), the ratio even the right model reaches when fitted with p coefficients to G other "
        "subjects (<code>within_floor</code>). <code>share_within</code>: the share of units within their own "
        "SD (about 0.68 for the right model). Units: those of the quantity (its name ends in it; a cycle's "
        "RMSE in deg; a step quantity compared dimensionless is named so: step_length_hat s / L, "
        "step_frequency_hat f √(L / g)). Data sets: " + sets
        + ". Computed in this build by <code>gaitdata.pipeline.validation</code> (as "
        "<code>benchmarks/validation.py</code> prints it); also " + f"<a href='tables/{TABLE_NAME}.csv'>"
        f"tables/{TABLE_NAME}.csv</a>.</p>")
    refused = validation.refused_units(summary)
    if len(refused):
        parts.append(f"<p><b>{len(refused)}</b> held-out unit(s) not scored: the model fitted without them refuses "
                     "their speed, as it would refuse a user (an extrapolation that breaks a physical relation): "
                     + "; ".join(f"{_E(r.dataset)} {_E(str(r.unit))} at {r.speed_mps:.3f} m/s"
                                 for r in refused.itertuples(index=False)) + ".</p>")
    counts = summary.groupby("dataset", sort=False).agg(comparisons=("within", "size"), within=("within", "sum"),
                                                        within_floor=("within_floor", "sum"))
    parts.append("<div class='scroll'><table><tr><th>data set</th><th>pooled comparisons</th><th>within 1 SD</th>"
                 "<th>within 1 SD x floor</th></tr>" + "".join(
                     f"<tr><td>{_E(str(name))}</td><td class='num'>{int(r.comparisons)}</td>"
                     f"<td class='num'>{int(r.within)}</td><td class='num'>{int(r.within_floor)}</td></tr>"
                     for name, r in counts.iterrows()) + "</table></div>")
    head = "".join(f"<th>{_E(c)}</th>" for c in COLUMNS)
    body = "".join("<tr>" + "".join(f"<td>{_cell(r[c])}</td>" for c in COLUMNS) + "</tr>"
                   for _, r in summary.iterrows())
    parts.append(f"<details><summary>every pooled comparison ({len(summary)})</summary><div class='scroll'>"
                 f"<table><tr>{head}</tr>{body}</table></div></details>")
    return parts
