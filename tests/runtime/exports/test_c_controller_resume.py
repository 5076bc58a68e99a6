"""The C controller's resume (`gd_resume`) against `GaitController.resume`: stop-resume histories, tick by tick.

The same commands through the C driver (c/driver.c) and the Python controller on the same compact
table, compared as test_c_controller.py compares its histories: every setpoint within 0.01 deg
(float64) / 0.05 deg (float32), the flags and the shape speed equal in float64.
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.exports import write_table

DT = 0.001
#: Largest angle difference C - Python, deg, by build (float64, float32), as test_c_controller.py allows.
TOLERANCE_DEG = {True: 0.01, False: 0.05}
BUILDS = [("adult", True), ("adult", False), ("child", True)]


def _speeds(speeds) -> list:
    return [("s", DT, float(v)) for v in speeds]


def _histories() -> list:
    """(name, population, commands): a stop, then resume() with the carrier going on, in the ways it can come."""
    walk, run = 5 / 3.6, 8 / 3.6
    braking = np.maximum(0.0, walk - 4.0 * DT * np.arange(1, 700))
    ramp = np.minimum(walk + 0.5 * DT * np.arange(1, 2001), 2.4)          # the carrier speeds up while resuming
    distance = run * DT * np.arange(1, 3501)
    return [
        ("after the stop, 8 km/h", "adult",
         [("init", 0.0), ("reset", run, 0.0), *_speeds([run] * 50), ("stop", 0.3), *_speeds([run] * 500), ("resume",),
          *_speeds([run] * 2400)]),
        ("0.15 s into the stop, 8 km/h", "adult",
         [("init", 0.25), ("reset", run, 0.25), *_speeds([run] * 50), ("stop", 0.0), *_speeds([run] * 150),
          ("resume",), *_speeds([run] * 1000)]),
        ("the carrier speeds up while resuming", "child",
         [("init", 0.5), ("reset", walk, 0.5), *_speeds([walk] * 50), ("stop", 0.3), *_speeds([walk] * 400),
          ("resume",), *_speeds(ramp)]),
        ("the carrier brakes while resuming", "child",
         [("init", 0.0), ("reset", walk, 0.0), *_speeds([walk] * 50), ("stop", 0.3), *_speeds([walk] * 400),
          ("resume",), *_speeds([walk] * 500), *_speeds(braking), *_speeds([0.0] * 200)]),
        ("stop again while resuming, motor limits", "adult",
         [("limits", 400.0, 8000.0), ("init", 0.0), ("reset", walk, 0.0), *_speeds([walk] * 50), ("stop", 0.3),
          *_speeds([walk] * 400), ("resume",), *_speeds([walk] * 600), ("stop", 0.0), *_speeds([walk] * 1500)]),
        ("encoder, unfiltered", "child",
         [("filter", 0.0), ("init", 0.0), ("reset", run, 0.0), *[("d", DT, float(x)) for x in distance[:50]],
          ("stop", 0.0), *[("d", DT, float(x)) for x in distance[50:1000]], ("resume",),
          *[("d", DT, float(x)) for x in distance[1000:]]]),
    ]


HISTORIES = _histories()


@pytest.fixture(scope="module")
def programs(cc, compact_adult_180cm, compact_child_115cm, tmp_path_factory):
    """The driver built against the presets' mannequins' C files (adult float32 and float64, child float64)."""
    tables = {"adult": compact_adult_180cm, "child": compact_child_115cm}
    built = {}
    for population, double in BUILDS:
        directory = tmp_path_factory.mktemp(f"resume_{population}_{int(double)}")
        source, _ = write_table(tables[population], directory / "gait.c", "c")
        built[population, double] = (tables[population], cc.build([source, cc.driver], directory / "driver",
                                                                  double=double))
    return built


@pytest.fixture(scope="module")
def python_rows(cc):
    """``python_rows(table, name, history)``: the history through GaitController, run once for both builds."""
    kept = {}

    def rows(table, name: str, history) -> np.ndarray:
        if name not in kept:
            kept[name] = np.array(cc.run_python(table, history))
        return kept[name]
    return rows


@pytest.mark.parametrize("population, double", BUILDS, ids=[f"{p}-{'float64' if d else 'float32'}" for p, d in BUILDS])
def test_c_resume_follows_the_python_resume(cc, programs, python_rows, population, double):
    """Each history of its population: angles within the build's tolerance, flags and shape speed equal (float64)."""
    table, program = programs[population, double]
    for name, _, history in (h for h in HISTORIES if h[1] == population):
        python = python_rows(table, name, history)
        c = cc.run_c(program, history)
        assert c.shape == python.shape and (c[:, 0] == 0).all(), name
        assert np.abs(c[:, 5:11] - python[:, 5:11]).max() <= TOLERANCE_DEG[double], name
        if double:
            np.testing.assert_array_equal(c[:, 12:18], python[:, 12:18], err_msg=name)
            assert np.abs(c[:, 4] - python[:, 4]).max() <= 1e-6, name
        shape = python[1:, 4]       # (a first distance only sets where the carrier is: from the second tick on)
        # the shape speed never jumps (the old resume's did, by the carrier's whole speed in a tick); its steepest
        # ticks are the stop profile's deceleration (up to 11 m/s^2 in stop(0.3) from 8 km/h) times the band slew's
        # lag ratio below the band (gaitdata.controller.band; measured 13.6 m/s^2)
        assert np.abs(np.diff(shape)).max() <= 0.015, name
