"""The verdict of a recorded run as JSON and as one HTML page with its figure (inline SVG, no matplotlib).

Both carry the coefficient file's ``values_version`` and ``content_sha256`` (the plan they were
checked against), the log read, the scenario, every threshold and every requirement with its number.
The page's figure is drawn here as SVG polylines: the carrier's speed against time, and each leg
joint's measured angle over the plan's.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path

import numpy as np

from .._atomic import atomic_open
from .._version import __version__
from .checks import RunVerdict

__all__ = ["verdict_document", "write_verdict_json", "write_verdict_html"]

_WIDTH, _HEIGHT, _PAD = 720, 170, 40


def verdict_document(verdict: RunVerdict, *, model, log_source: str) -> dict:
    """The verdict with what it was checked against (JSON-ready)."""
    document = model.document
    return dict(verdict.to_json(), written_by={"package": "gaitdata", "version": __version__}, log=log_source,
                coefficients={"values_version": document.get("values_version"),
                              "content_sha256": document.get("content_sha256"),
                              "values_note": getattr(model, "values_note", None)})


def write_verdict_json(path, document: dict) -> Path:
    """Write the verdict document (atomically; the same inputs give the same bytes)."""
    path = Path(path)
    with atomic_open(path, "wb") as handle:
        handle.write((json.dumps(document, indent=2, sort_keys=True, allow_nan=False) + "\n").encode("utf-8"))
    return path


def _polyline(x: np.ndarray, y: np.ndarray, box: tuple, colour: str, dash: str = "") -> str:
    (x0, x1), (y0, y1) = box
    keep = np.isfinite(x) & np.isfinite(y)
    step = max(1, int(keep.sum() // 1500))
    px = _PAD + (x[keep][::step] - x0) / ((x1 - x0) or 1) * (_WIDTH - 2 * _PAD)
    py = _HEIGHT - _PAD / 2 - (y[keep][::step] - y0) / ((y1 - y0) or 1) * (_HEIGHT - 1.5 * _PAD)
    points = " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(px, py))
    extra = f' stroke-dasharray="{dash}"' if dash else ""
    return f'<polyline fill="none" stroke="{colour}" stroke-width="1.3"{extra} points="{points}"/>'


def _panel(title: str, time: np.ndarray, series: list) -> str:
    values = np.concatenate([s[0][np.isfinite(s[0])] for s in series]) if series else np.zeros(1)
    lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
    box = ((float(time[0]), float(time[-1])), (lo, hi if hi > lo else lo + 1))
    lines = "".join(_polyline(time, y, box, colour, dash) for y, colour, dash in series)
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{_WIDTH}" height="{_HEIGHT}" role="img" '
            f'aria-label="{html.escape(title)}"><rect width="100%" height="100%" fill="white"/>'
            f'<text x="{_PAD}" y="14" font-size="12">{html.escape(title)} ({lo:.3g} to {hi:.3g}; '
            f't {time[0]:.2f}-{time[-1]:.2f} s)</text>{lines}</svg>')


def write_verdict_html(path, verdict: RunVerdict, document: dict) -> Path:
    """One page: the verdict table, the figure (speed; measured and planned leg angles), the provenance."""
    time = verdict.time_s
    figures = [_panel("carrier speed, m/s", time, [(np.asarray(verdict.speed_mps, dtype=float), "#1f4e79", "")])]
    for joint in ("hip_right", "knee_right", "shoulder_right"):
        if joint in verdict.measured:
            lines = [(verdict.measured[joint], "#b03a2e", ""), (verdict.reference[joint], "#555", "4 3")]
            figures.append(_panel(f"{joint}, deg: measured (solid) and plan (dashed)", time, lines))
    rows = "".join(
        f"<tr class=\"{'pass' if r['passed'] else 'fail'}\"><td>{html.escape(r['id'])}</td>"
        f"<td>{html.escape(r['requirement'])}</td><td>{_number(r['measured'])}</td><td>{_number(r['limit'])}</td>"
        f"<td>{html.escape(r['unit'])}</td><td>{'pass' if r['passed'] else 'FAIL'}</td>"
        f"<td>{html.escape(r['note'])}</td></tr>" for r in document["requirements"])
    coefficients = document["coefficients"]
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>gaitdata: recorded run, {html.escape(verdict.scenario)}</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:60em}}td,th{{border:1px solid #ccc;padding:3px 6px}}
table{{border-collapse:collapse}}tr.fail td{{background:#f9d6d2}}tr.pass td:nth-child(6){{color:#1e7b34}}</style>
</head><body><h1>Recorded run: {html.escape(verdict.scenario)} &mdash; {'PASS' if verdict.passed else 'FAIL'}</h1>
<p>Log: {html.escape(document['log'])}<br>Checked against the plan of gaitdata {html.escape(__version__)},
coefficient values {html.escape(str(coefficients['values_version']))}, content sha256
<code>{html.escape(str(coefficients['content_sha256']))}</code>.</p>
<table><tr><th>id</th><th>requirement</th><th>measured</th><th>limit</th><th>unit</th><th>verdict</th><th>note</th></tr>
{rows}</table>
<h2>Figure</h2>{''.join(figures)}
<h2>Thresholds</h2><pre>{html.escape(json.dumps(document['thresholds'], indent=1, sort_keys=True))}</pre>
<h2>Notes</h2><ul>{''.join(f'<li>{html.escape(n)}</li>' for n in document['notes'])}</ul>
</body></html>
"""
    path = Path(path)
    with atomic_open(path, "w", encoding="utf-8") as handle:
        handle.write(page)
    return path


def _number(value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.4g}"
