"""The presets page's offline against online: each preset's figures, the package function's, and the causal command."""

from __future__ import annotations

import pytest

from gaitdata.pipeline.report.presets import OFFLINE_RATE_HZ
from gaitdata.scenarios import get_preset, presets

HEADER = ["band window", "start and stop, deg", "steady gait, deg", "phase, mcycles"]


@pytest.fixture
def page(build, page_tables):
    """presets.html's text and its offline - online table per preset (header first), by preset name."""
    text = (build.build_dir / "presets.html").read_text(encoding="utf-8")
    found = {heading: rows for heading, rows in page_tables(text).tables if rows and rows[0] == HEADER}
    return text, found


def test_every_moving_preset_shows_both_band_windows_and_the_standing_one_none(page):
    """A table per moving preset, a row per band window; the adult's 5 km/h causal rows say they are the same plan.

    (The 1.154 m child's band starts at 1.52 m/s, within `BAND_APPROACH_MPS` of 5 km/h: its causal plan is made.)
    """
    text, found = page
    assert set(found) == {p.name for p in presets() if p.moving}
    for name, rows in found.items():
        windows = [row[0].split(" ")[0] for row in rows[1:]]
        assert windows == ["centred", "causal"], name
        preset = get_preset(name)
        below = preset.target_class == "adult" and preset.speed_mps < 2.0
        assert rows[2][0].startswith("causal (the centred plan") == below, name
    assert f"at {OFFLINE_RATE_HZ:g} Hz (the page's rate" in text


def test_the_figures_are_the_package_functions(page, build, built_once):
    """CPFA's and CPNA's rows are `preset_offline_online` at the page's rate, to the digit printed."""
    from gaitdata import GaitModel
    from gaitdata.controller import build_table
    from gaitdata.controller.offline import preset_offline_online

    model = GaitModel.load(build.export_path)
    for name in ("euroncap-cpfa", "euroncap-cpna"):
        preset = get_preset(name)
        table = built_once(build_table)(model, request=preset.plan_request(model=model))
        results = preset_offline_online(model, preset, rate_hz=OFFLINE_RATE_HZ, table=table)
        rows = page[1][name][1:]
        assert [row[1:] for row in rows] == [[f"{r.start_stop_deg:.3f}", f"{r.steady_deg:.3f}",
                                              f"{1e3 * r.phase_cycles:.3f}"] for r in results], name


def test_the_causal_command_is_printed_where_the_default_file_misses_the_controller(page):
    """Only the 8 km/h presets (CPFA, FMVSS crossing-left) print ``scenario run ... --band-window causal``."""
    text, found = page
    for name, rows in found.items():
        command = f"gaitdata scenario run {name} --band-window causal --out {name}-causal.csv"
        misses = float(rows[1][1]) > 1.0
        assert (text.count(command) >= 1) == misses, name
    assert {n for n, rows in found.items() if float(rows[1][1]) > 1.0} == {"euroncap-cpfa", "fmvss127-crossing-left"}
