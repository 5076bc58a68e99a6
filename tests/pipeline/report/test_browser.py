"""The report in headless Chromium, offline: every page of the shared build (conftest.py) loads clean.

At 1280 px, on a 390 px phone and printed on A4: no sideways scroll, nothing clipped; axe-core finds no
serious or critical accessibility violation; no page holds a path of the machine that built it.
Chromium and ChromeDriver are Debian's packages; `browser.ensure_chromium` installs them when they
are missing (as root, as on CI), and the test fails, never skips, when they cannot be had; axe-core
comes with the ``test`` extra (axe-selenium-python-nhsuk).
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.pipeline.report import browser

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def chromium():
    try:
        return browser.ensure_chromium()
    except browser.BrowserUnavailable as exc:
        pytest.fail(f"the browser test needs Chromium: {exc}")


class _SharedSession:
    """The module's Chromium session as `browser.check_report` gets it: every call but ``quit`` is the session's."""

    def __init__(self, driver):
        self._driver = driver

    def __getattr__(self, name):
        return getattr(self._driver, name)

    def quit(self):
        """Kept open: the module's `session` quits it once, at the module's end."""


@pytest.fixture(scope="module")
def session(chromium):
    """One Chromium session for the module's checks and the explorer (`browser._driver`), quit at the module's end.

    `browser.check_report` opens a session of its own per call: its pages are loaded each from a blank page with
    the view applied and the logs dropped (`browser._check_page`), so a session shared by the calls checks what
    sessions of their own would; each start was ~2.5 CPU-s (Chromium's processes), four in this module.
    """
    import shutil
    import tempfile
    from pathlib import Path

    profile = Path(tempfile.mkdtemp(prefix="gaitdata-browser-test-"))
    driver = browser._driver(profile)
    try:
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(browser, "_driver", lambda profile: _SharedSession(driver))
            yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture(scope="module")
def reports(build, session):
    # No screenshots of the shared build: what is checked of them (a PNG per screen view at its width, the page
    # printed as a PDF, the height cap) does not depend on the pages, and test_screenshots_are_written checks it on
    # a small build; they were ~15 of the ~57 CPU-s Chromium spent here. Every page is still laid out and checked
    # in every view (the reports are the same with and without them).
    return browser.check_report(build.build_dir, screenshots=None)


def test_every_page_is_checked(build, reports):
    pages = browser.report_pages(build.build_dir)
    assert [r.page for r in reports] == [str(p.relative_to(build.build_dir)) for p in pages]
    assert reports[0].page == "index.html" and len(reports) == 3 + len(list((build.build_dir / "html").glob("*.html")))
    assert {"explorer.html", "presets.html"} <= {r.page for r in reports}


def test_no_page_has_a_problem(reports):
    """Links and images resolve, no console error, nothing off the build, no machine path, no serious or critical
    accessibility violation, and at 1280 px, 390 px and on A4 paper no sideways scroll and nothing clipped.
    """
    assert {r.page: r.problems for r in reports if r.problems} == {}


def test_every_page_was_checked_in_every_view_and_by_axe(reports):
    """Each page has its width at 1280 px, 390 px and on A4 (none wider than the view) and axe-core's verdict."""
    for r in reports:
        assert r.widths == {"desktop": browser.WIDTH_PX, "phone": browser.PHONE_WIDTH_PX,
                            "print": browser.PRINT_WIDTH_PX}, r.page
        assert r.clipped == {"desktop": 0, "phone": 0, "print": 0}, r.page
        assert set(r.violations_by_impact()) == set(browser.IMPACTS)
        assert not any(v["impact"] in browser.BLOCKING_IMPACTS for v in r.violations), r.page


def test_every_figure_loaded_on_the_index(build, reports):
    assert reports[0].images == len(list((build.build_dir / "figures").glob("*.png")))


def test_the_shared_build_is_checked_without_screenshots(build, reports):
    """The shared build's check takes no screenshots (`reports`): none listed, no screenshots directory."""
    assert all(r.screenshots == {} and r.screenshot is None for r in reports)
    assert not (build.build_dir / "screenshots").exists()


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == PNG_SIGNATURE
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_screenshots_are_written(tmp_path, session):
    """A full-page PNG per screen view at its width (the whole page, at most `SCREENSHOT_MAX_HEIGHT_PX` tall), and
    the page printed on A4 as a PDF, for every page, under ``<build>/screenshots/<view>/`` by default.

    On a small build (an index and a notebook page taller than the cap): what is checked does not depend on
    what the pages hold, and the report's own pages are laid out in every view by `reports`.
    """
    build = tmp_path / "build"
    (build / "html").mkdir(parents=True)
    head = "<!DOCTYPE html><html lang='en'><head><meta name='viewport' content='width=device-width, initial-scale=1'>"
    (build / "index.html").write_text(head + "<title>short</title></head><body><main><p>a short page</p>"
                                      "<a href='html/long.html'>long</a></main></body></html>", encoding="utf-8")
    tall_px = browser.SCREENSHOT_MAX_HEIGHT_PX + 2000
    (build / "html" / "long.html").write_text(head + f"<title>long</title></head><body><main><div style='height:"
                                              f"{tall_px}px'>a tall page</div><a href='../index.html'>back</a>"
                                              "</main></body></html>", encoding="utf-8")
    reports = browser.check_report(build, accessibility=False)
    assert [r.page for r in reports] == ["index.html", "html/long.html"]
    for r, stem in zip(reports, ("index", "html_long")):
        assert r.problems == [], r.page
        assert set(r.screenshots) == {view.name for view in browser.VIEWS}
        heights = []
        for view, width in (("desktop", browser.WIDTH_PX), ("phone", browser.PHONE_WIDTH_PX)):
            assert r.screenshots[view] == build / "screenshots" / view / f"{stem}.png"
            png_width, png_height = _png_size(r.screenshots[view].read_bytes())
            assert png_width == width, (r.page, view)
            heights.append(png_height)
        assert r.screenshot == r.screenshots["desktop"]
        assert r.screenshots["print"] == build / "screenshots" / "print" / f"{stem}.pdf"
        assert r.screenshots["print"].read_bytes()[:5] == b"%PDF-", r.page
        if stem == "index":  # a page shorter than the window: the window's height
            assert heights == [view.height_px for view in browser.VIEWS if not view.paper], heights
        else:                # a page taller than the cap stops at the cap
            assert heights == [browser.SCREENSHOT_MAX_HEIGHT_PX] * 2, heights


def test_the_check_finds_broken_pages(tmp_path, session):
    """A missing file, a missing anchor, a broken image, a script from the network, a console error, a page
    wider than the window, an image without alt text, unreadable grey text and a machine path are each reported;
    a page that is fine at 1280 px but wider than a phone, or cut on paper, is reported for that view only.
    """
    build = tmp_path / "build"
    (build / "html").mkdir(parents=True)
    (build / "index.html").write_text(
        "<!DOCTYPE html><html lang='en'><head><title>broken</title>"
        "<script src='https://cdn.example.invalid/x.js'></script></head><body><main>"
        "<a href='missing.html'>a</a> <a href='#nowhere'>b</a> <a href='html/page.html'>c</a>"
        "<img src='figures/none.png'><div style='width:3000px'>wide</div>"
        "<p style='color:#bbb'>grey on white</p><p>built in /home/builder/gaitdata</p>"
        "<script>console.error('broken on purpose')</script></main></body></html>", encoding="utf-8")
    (build / "html" / "page.html").write_text(
        "<!DOCTYPE html><html lang='en'><head><title>fine on a desktop</title>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'></head>"
        "<body><main><a href='../index.html'>back</a><div style='width:760px'>a fixed chart</div>"
        "<div style='overflow:hidden;width:100%'><p style='width:900px;white-space:nowrap'>a table cut on paper, "
        + "text " * 40 + "</p></div>"
        "</main></body></html>")
    index, page = browser.check_report(build, screenshots=None)
    text = " | ".join(index.problems)
    for expected in ("missing file", "missing anchor #nowhere", "image did not load", "console error",
                     "request off the build: https://cdn.example.invalid/x.js", "scrolls sideways at 1280 px",
                     "accessibility (critical): image-alt", "accessibility (serious): color-contrast",
                     "a path of the machine that built it: /home/builder"):
        assert expected in text
    assert page.widths["desktop"] == browser.WIDTH_PX and page.widths["phone"] > browser.PHONE_WIDTH_PX
    assert any("scrolls sideways at 390 px" in p for p in page.problems)
    assert page.clipped["print"] > 0 and any("beyond the edge on A4 paper" in p for p in page.problems)
    assert not any("1280 px" in p for p in page.problems)


def test_machine_paths_finds_the_build_machine_and_not_base64():
    """The repository, the build directory and a home directory are found; an embedded image's text is not."""
    text = ("<img src='data:image/png;base64,AAAA/home/xBBBB/tmp/yCC'> see /work/wt/x/src/a.py:12 and "
            "C:\\Users\\me\\gaitdata; fine: build/tables/x.csv, https://example.org/home/y")
    found = browser.machine_paths(text, roots=["/work/wt/x"])
    assert found[0].startswith("/work/wt/x/src/a.py") and any(p.startswith("C:") for p in found)
    assert not any("xBBBB" in p or "example.org" in p for p in found)
    assert browser.machine_paths("build/tables/x.csv and ../index.html") == []


# -- the interactive page ------------------------------------------------------------------------------

#: (population, height cm, speed, unit, model set): walking and running, adults and children, both units.
EXPLORER_CASES = [
    ("adult", 180.0, 5.0, "kmh", "refit"), ("adult", 180.0, 3.0, "mps", "refit"), ("adult", 172.5, 1.1, "mps", "refit"),
    ("adult", 180.0, 8.0, "kmh", "yi2013"), ("adult", 165.0, 4.0, "mps", "yi2013"),
    ("child", 115.4, 5.0, "kmh", "refit"), ("child", 115.4, 2.6, "mps", "refit"), ("child", 131.0, 3.0, "kmh", "refit"),
]


def _set(driver, element_id: str, value: str) -> None:
    element = driver.find_element("id", element_id)
    driver.execute_script("arguments[0].value = arguments[1]; arguments[0].dispatchEvent(new Event('change'))",
                          element, value)


def _pick(driver, **fields) -> None:
    """Set the form's fields (population, model_set, speed_unit, height_cm, speed) in this order."""
    for element_id in ("population", "model_set", "speed_unit", "height_cm", "speed"):
        if element_id in fields:
            _set(driver, element_id, fields[element_id])


def _shown(driver) -> dict:
    rows = driver.execute_script("return Array.from(document.querySelectorAll('#values tr'))"
                                 ".map(r => [r.dataset.name, r.children[1].textContent])")
    return {name: text for name, text in rows}


@pytest.fixture(scope="module")
def explorer_page(build, session):
    """The explorer in the module's session, in the window as Chromium opens it (the checks' view emulation cleared)."""
    session.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    session.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": ""})
    session.get((build.build_dir / "explorer.html").resolve().as_uri())
    return session


def _bounds(build, page_tables) -> dict:
    """The per-parameter error bound printed on the page."""
    text = (build.build_dir / "explorer.html").read_text(encoding="utf-8")
    rows = [rows for heading, rows in page_tables(text).tables if heading == "interpolation"][0]
    return {row[0]: float(row[1]) for row in rows[1:]}


@pytest.mark.parametrize("population, height_cm, speed, unit, model_set", EXPLORER_CASES)
def test_the_explorer_shows_what_gaitdata_params_says(build, explorer_page, capsys, page_tables, gaitdata_params,
                                                      population, height_cm, speed, unit, model_set):
    """Set the form in the browser; every number shown matches ``gaitdata params --json`` to 3 significant digits
    and lies within the page's own stated interpolation error (plus the 4-digit display rounding).
    """
    _pick(explorer_page, population=population, model_set=model_set, speed_unit=unit, height_cm=f"{height_cm:g}",
          speed=f"{speed:g}")
    shown = _shown(explorer_page)
    speed_kmh = speed if unit == "kmh" else speed * 3.6
    status = gaitdata_params(capsys, speed_kmh, population, height_cm, model_set)
    assert status is not None and shown, (population, model_set, speed, unit)
    assert explorer_page.find_element("id", "gait").text == status["gait"]
    bounds = _bounds(build, page_tables)
    values = dict(status["values"], leg_length_m=status["leg_length_m"])
    assert set(shown) == {k for k, v in values.items() if v is not None}
    for name, text in shown.items():
        assert ("†" in text) == (name in status["outside_data_mps"]), name
        number, truth = float(text.split()[0]), float(values[name])
        assert number == pytest.approx(truth, rel=5e-3, abs=5e-3 * max(abs(truth), 1.0)), name
        assert abs(number - truth) <= bounds[name] + 5e-4 * abs(truth) + 1e-12, name


def test_the_explorer_refuses_where_gaitdata_params_refuses(explorer_page, capsys, gaitdata_params):
    _pick(explorer_page, population="child", model_set="yi2013", speed_unit="kmh", height_cm="115.4", speed="5")
    assert gaitdata_params(capsys, 5.0, "child", 115.4, "yi2013") is None
    assert _shown(explorer_page) == {} and "has no child model" in explorer_page.find_element("id", "message").text
    _pick(explorer_page, population="adult", model_set="refit", height_cm="180", speed="30")
    assert gaitdata_params(capsys, 30.0, "adult", 180.0, "refit") is None
    assert _shown(explorer_page) == {} and "outside" in explorer_page.find_element("id", "message").text


def test_changing_the_speed_changes_the_numbers(explorer_page):
    _pick(explorer_page, population="adult", model_set="refit", speed_unit="kmh", height_cm="180", speed="3")
    slow = _shown(explorer_page)
    _set(explorer_page, "speed", "5")
    fast = _shown(explorer_page)
    assert float(fast["step_length_m"]) > float(slow["step_length_m"])
    assert float(fast["cadence_steps_per_min"]) > float(slow["cadence_steps_per_min"])


#: (population, height cm, speed km/h): walking and running, and a height other than the table's reference body.
CYCLE_CASES = [("adult", 180.0, 5.0), ("adult", 165.0, 12.0), ("child", 115.4, 5.0), ("child", 131.0, 9.0)]


def _cycles(driver) -> dict:
    return driver.execute_script("const d = document.getElementById('cycles').dataset; "
                                 "return {hip: JSON.parse(d.hip), knee: JSON.parse(d.knee), "
                                 "shoulder: JSON.parse(d.shoulder)}")


@pytest.mark.parametrize("population, height_cm, speed_kmh", CYCLE_CASES)
def test_the_explorer_draws_the_planned_cycle_at_that_height_and_speed(explorer_page, population, height_cm,
                                                                         speed_kmh):
    """The drawn cycle equals the controller's table built at that height itself, within 0.15 deg.

    The page's table is built once at the reference body and read in dimensionless speed; the check
    builds the table at the height asked, so it also tests that the angles depend on the speed only
    through v / sqrt(g L).
    """
    from gaitdata import GaitModel
    from gaitdata.controller import build_table

    _pick(explorer_page, population=population, model_set="refit", speed_unit="kmh", height_cm=f"{height_cm:g}",
          speed=f"{speed_kmh:g}")
    drawn = _cycles(explorer_page)
    table = build_table(GaitModel.load(), population=population, height_cm=height_cm, phase_points=50)
    speed = speed_kmh / 3.6
    for joint, values in drawn.items():
        if joint not in table.angles_deg:
            continue
        grid = table.angles_deg[joint]
        expected = [float(np.interp(speed, table.speeds_mps, grid[:, k])) for k in range(grid.shape[1])]
        assert len(values) == grid.shape[1] + 1 and values[-1] == values[0], joint
        assert np.abs(np.array(values[:-1]) - expected).max() < 0.15, joint


def test_changing_the_speed_changes_the_drawn_cycle(explorer_page):
    _pick(explorer_page, population="adult", model_set="refit", speed_unit="kmh", height_cm="180", speed="3")
    slow = _cycles(explorer_page)
    _set(explorer_page, "speed", "6")
    fast = _cycles(explorer_page)
    assert np.ptp(fast["hip"]) > np.ptp(slow["hip"]) + 1.0     # a faster walk swings the thigh further
    assert explorer_page.find_element("id", "cycle_knee").get_attribute("points") != ""


def _message(driver) -> str:
    return driver.find_element("id", "message").text


def test_the_explorer_reads_a_decimal_comma_and_refuses_what_is_not_a_number(explorer_page):
    """"5,5" is 5.5 km/h; "0x10", "55 km/h", "1e1" and "5,5,5" are refused by name, never read as another number."""
    _pick(explorer_page, population="adult", model_set="refit", speed_unit="kmh", height_cm="180", speed="5,5")
    comma = _shown(explorer_page)
    _set(explorer_page, "speed", "5.5")
    assert comma == _shown(explorer_page) and comma
    for text in ("0x10", "55 km/h", "1e1", "5,5,5", ""):
        _set(explorer_page, "speed", text)
        assert _shown(explorer_page) == {} and "not a number" in _message(explorer_page), text
    _set(explorer_page, "speed", "5")
    _set(explorer_page, "height_cm", "180,0")
    assert _shown(explorer_page) and _message(explorer_page) == ""


def test_the_explorer_shows_the_intervals_gaitdata_params_gives(explorer_page, capsys, gaitdata_params):
    """The 95 % interval beside each fitted value is ``gaitdata params --json``'s, to 3 significant digits."""
    _pick(explorer_page, population="child", model_set="refit", speed_unit="kmh", height_cm="115.4", speed="4")
    shown = dict(explorer_page.execute_script("return Array.from(document.querySelectorAll('#values tr'))"
                                              ".map(r => [r.dataset.name, r.children[2].textContent])"))
    status = gaitdata_params(capsys, 4.0, "child", 115.4, "refit")
    intervals = status["prediction_interval_95"]
    assert intervals and {name for name, text in shown.items() if text} == set(intervals)
    for name, (lo, hi) in intervals.items():
        page_lo, page_hi = (float(x) for x in shown[name].split(" to "))
        assert (page_lo, page_hi) == pytest.approx((lo, hi), rel=5e-3, abs=5e-3), name


def test_the_explorer_keeps_its_state_in_the_address(build, explorer_page):
    """A link with the fields in its fragment opens that view; changing a field writes it into the address."""
    page = (build.build_dir / "explorer.html").resolve().as_uri()
    explorer_page.get(page + "#population=child&model_set=refit&height_cm=131&speed=3&speed_unit=kmh")
    assert explorer_page.find_element("id", "population").get_attribute("value") == "child"
    assert explorer_page.find_element("id", "height_cm").get_attribute("value") == "131"
    linked = _shown(explorer_page)
    assert linked
    _set(explorer_page, "speed", "4")
    assert "speed=4" in explorer_page.execute_script("return location.hash")
    explorer_page.get(page + "#population=child&model_set=refit&height_cm=131&speed=3&speed_unit=kmh")
    assert _shown(explorer_page) == linked


def test_the_explorer_states_its_height_range_beside_the_field(explorer_page):
    """The table's adult heights and the command line's wider range are said next to the height field."""
    from gaitdata.model import HEIGHT_RANGE_CM
    from gaitdata.pipeline.report.explorer_table import HEIGHTS_CM

    _pick(explorer_page, population="adult", model_set="refit", speed_unit="kmh", height_cm="180", speed="5")
    text = explorer_page.find_element("id", "height_range").text
    assert f"{HEIGHTS_CM['adult'][0]}-{HEIGHTS_CM['adult'][-1]} cm" in text
    assert f"{HEIGHT_RANGE_CM[0]:g}-{HEIGHT_RANGE_CM[1]:g} cm" in text
    _set(explorer_page, "height_cm", "215")
    assert "gaitdata params takes" in _message(explorer_page) and _shown(explorer_page) == {}


def test_the_explorer_flags_extrapolated_inputs_of_derived_values_and_physical_ranges(explorer_page):
    """A derived value of an extrapolated input is flagged ‡; a timing outside 0-100 % and an angle beyond the
    physical range are flagged !, as well as extrapolated ones †.
    """
    flags = explorer_page.execute_script(
        "const r = {values: {knee_swing_range_deg: 40, knee_swing_flexion_deg: 60, hip_flexion_pct: -19.75, "
        "knee_stance_extension_deg: -137.9}, outside: {knee_swing_flexion_deg: [2, 4]}, "
        "units: {knee_swing_range_deg: 'deg', knee_swing_flexion_deg: 'deg', hip_flexion_pct: '%cycle', "
        "knee_stance_extension_deg: 'deg'}};"
        "return Object.fromEntries(Object.keys(r.values).map(n => [n, flags(r, n).join('; ')]));")
    assert flags["knee_swing_flexion_deg"].startswith("† outside its own data")
    assert flags["knee_swing_range_deg"].startswith("‡ derived from extrapolated knee_swing_flexion_deg")
    assert flags["hip_flexion_pct"].startswith("! outside one gait cycle")
    assert flags["knee_stance_extension_deg"].startswith("! outside the physical range")
