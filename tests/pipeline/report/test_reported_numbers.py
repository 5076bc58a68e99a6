"""The numbers the notebooks report, asserted on the library functions that write them.

Each notebook table is one call of a library function (the notebook saves its result; the
notebook test checks the saved CSV is that result). So the numbers are tested here, one test
per function, without running a notebook. Tolerances are per quantity and say why.
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import GaitModel, trajectory
from gaitdata.pipeline.audit.findings import run_audit
from gaitdata.pipeline.models import running
from gaitdata.pipeline.models import walking as refit
from gaitdata.pipeline.models.reference import adult_leg_length_m
from gaitdata.pipeline.report import tables
from gaitdata.pipeline.sources import schwartz2008
from gaitdata.scaling import G_MPS2

#: Slopes and their interval ends: the notebook prints them to 3 decimals.
SLOPE_ABS = 1e-3
#: Published curves evaluated by the package against the printed polynomial typed here: only
#: rounding of the written CSV (6 significant digits) separates them.
PRINTED_REL = 1e-5
#: Refit step length (m) at one speed: 5 mm, a tenth of the refit's 95 % confidence half-width.
STEP_LENGTH_ABS_M = 0.005
#: Refit step frequency (steps/s) at one speed: 0.02 steps/s (about 1 % at 1.2 m/s).
STEP_FREQUENCY_ABS = 0.02
#: Ends of the refit's speed domain (m/s): the 25 group speeds span about 0.5-2.06 m/s at 169 cm.
DOMAIN_ABS_MPS = 0.005
#: A joint range on a measured mean curve (deg): half a degree, the resolution the curves are read at.
RANGE_ABS_DEG = 0.5
#: A peak angle on a measured mean curve (deg).
PEAK_ABS_DEG = 0.3


@pytest.fixture(scope="module")
def slope_table():
    return tables.slope_check_table().set_index("dataset")


def test_slope_check_table(slope_table):
    """Öberg 1993, 12 groups: slope 0.986 [0.930, 1.043]; the paper's 1.06 is outside every CI."""
    t = slope_table
    assert t.loc["oberg1993", "slope"] == pytest.approx(0.9862, abs=SLOPE_ABS)
    assert t.loc["oberg1993", "slope_ci_low"] == pytest.approx(0.9296, abs=SLOPE_ABS)
    assert t.loc["oberg1993", "slope_ci_high"] == pytest.approx(1.0427, abs=SLOPE_ABS)
    assert t.loc["hollman2011", "slope"] == pytest.approx(0.9764, abs=SLOPE_ABS)
    assert t.loc["schwartz2008_dimensionless", "slope"] == pytest.approx(1.0087, abs=SLOPE_ABS)
    assert t.loc["all_pooled_dimensionless", "n"] == 25
    data = t[t["is_data"]]
    assert not data["published_slope_in_ci"].astype(bool).any()
    assert data["slope_ci_high"].max() < tables.PUBLISHED_SLOPE


def test_slope_check_table_published_curves(slope_table):
    """The published curves' own lines, recomputed here from the printed Table 1 and 2 polynomials."""
    t = slope_table
    v = np.round(np.arange(0.6, 2.4 + 0.005, 0.01), 10)
    product = (0.0067 * v**2 + 0.2306 * v + 0.3243) * (-0.439 * v**2 + 2.0605 * v + 0.1256)
    assert t.loc["yi2013_table1_curves", "slope"] == pytest.approx(np.polyfit(v, product, 1)[0], rel=PRINTED_REL)
    assert np.isnan(t.loc["yi2013_table1_curves", "slope_ci_low"])
    v = np.round(np.arange(3.2, 9.0 + 0.005, 0.01), 10)
    product = (0.0047 * v**2 + 0.1931 * v + 0.3634) * (0.0042 * v**3 - 0.1131 * v**2 + 0.9712 * v + 0.9902)
    assert t.loc["yi2013_table2_curves", "slope"] == pytest.approx(np.polyfit(v, product, 1)[0], rel=PRINTED_REL)


def test_steps_published_vs_refit():
    """Published = Table 1 as printed (X in m/s); the refit is the JSON's (what gaitdata params gives), n and domain."""
    from gaitdata import GaitModel

    model = GaitModel.load()
    t = tables.steps_published_vs_refit(model=model)
    length = t[t["parameter"] == "step_length_m"].set_index("speed_mps")
    frequency = t[t["parameter"] == "step_frequency_steps_per_s"].set_index("speed_mps")
    v = length.index.to_numpy()
    np.testing.assert_allclose(length["published"], 0.0067 * v**2 + 0.2306 * v + 0.3243, rtol=PRINTED_REL)
    np.testing.assert_allclose(frequency["published"], -0.439 * v**2 + 2.0605 * v + 0.1256, rtol=PRINTED_REL)
    block = model.document["models"]["refit"]["populations"]["adult"]["walk"]
    leg = block["reference_leg_length_m"]
    inside = length[length["in_refit_domain"]].index.to_numpy()
    truth = model.params(inside, population="adult", gait="walk", leg_length_m=leg)
    np.testing.assert_allclose(length.loc[inside, "refit"], truth["step_length_m"], rtol=1e-9)
    np.testing.assert_allclose(frequency.loc[inside, "refit"], truth["step_frequency_steps_per_s"], rtol=1e-9)
    assert (t["refit_n"] == block["parameters"]["step_length_m"]["statistics"]["n"]).all()
    lo, hi = model.speed_domain_mps(population="adult", gait="walk")
    assert length["refit_domain_low_mps"].iloc[0] == pytest.approx(lo)
    assert length["refit_domain_high_mps"].iloc[0] == pytest.approx(hi)


def test_steps_published_vs_group_quadratic():
    """The comparison quadratic over the 25 group means: the old step-row fit, named for what it is."""
    t = tables.steps_published_vs_group_quadratic()
    length = t[t["parameter"] == "step_length_m"].set_index("speed_mps")
    assert length.loc[1.2, "quadratic"] == pytest.approx(0.617, abs=STEP_LENGTH_ABS_M)
    # both ends are Schwartz's children (very slow, very fast; published dimensionless) at the reference leg length
    speeds = schwartz2008.dimensionless_parameters().query("quantity == 'dimensionless_speed'")["mean"]
    root = np.sqrt(G_MPS2 * adult_leg_length_m())
    assert length.loc[1.2, "groups_domain_low_mps"] == pytest.approx(speeds.min() * root, abs=DOMAIN_ABS_MPS)
    assert length.loc[1.2, "groups_domain_high_mps"] == pytest.approx(speeds.max() * root, abs=DOMAIN_ABS_MPS)
    assert (t["quadratic_n"] == 25).all()
    inside = length[length["in_groups_domain"]]
    assert len(inside) > 0 and inside["published_in_quadratic_ci"].all()


def test_overlap_agreement():
    """Two parameters x the 20 adult groups (12 Öberg 1993 + 8 Hollman 2011)."""
    overlap = refit.overlap_agreement()
    assert len(overlap) == 2 * 20
    assert set(overlap["source"]) == {"oberg1993", "hollman2011"}


def test_published_fit_to_adult_groups():
    residuals = tables.published_fit_to_adult_groups()
    assert set(residuals["source"]) == {"oberg1993", "hollman2011"}
    assert (residuals["rms_residual"] >= residuals["mean_residual"].abs()).all()


def test_joint_rows_table():
    """Öberg 1994 at an ASSUMED speed; the free-speed knee swing range; the published hip range in cm/s."""
    t = tables.joint_rows_table()
    oberg = t[t["source"] == "oberg1994"]
    assert len(oberg) == 12
    assert oberg["speed_basis"].str.contains("ASSUMED").all()
    curves = t[t["source"] == "schwartz2008_mean_curve"]
    assert curves["derived"].str.contains("speed scaled").all()
    free = curves[curves["group"] == "free"].set_index("quantity")
    # Knee swing range on the free-speed mean curve: peak 59.1 deg minus stance extension ~6 deg.
    assert free.loc["knee_swing_range_deg", "measured"] == pytest.approx(52.9, abs=RANGE_ABS_DEG)
    v = free.loc["hip_range_deg", "speed_mps"]
    assert free.loc["hip_range_deg", "published"] == pytest.approx(27.8 + 16.0 * v, rel=PRINTED_REL)
    # The stance flexion/extension % rows are swapped against the measured timing.
    assert free.loc["knee_stance_flexion_pct", "measured"] < 20 < free.loc["knee_stance_flexion_pct", "published"]
    assert free.loc["knee_stance_extension_pct", "published"] < 20 < free.loc["knee_stance_extension_pct", "measured"]


def test_schwartz_extrema():
    """Extrema of the mean curves: timing bands of a normal gait; thigh = hip flexion - pelvic tilt."""
    hip = tables.schwartz_extrema("hip").set_index("speed_group")
    thigh = tables.schwartz_extrema("thigh").set_index("speed_group")
    assert len(hip) == len(thigh) == 5
    assert hip.loc["free", "knee_swing_flexion_deg"] == pytest.approx(59.1, abs=PEAK_ABS_DEG)
    assert 70 < hip.loc["free", "knee_swing_flexion_pct"] < 75
    assert hip["hip_flexion_pct"].between(85, 95).all()
    assert hip["hip_extension_pct"].between(45, 60).all()
    # Pelvic tilt is ~12 deg anterior: the thigh-to-vertical peak is lower by about that.
    assert (hip["hip_flexion_deg"] - thigh["hip_flexion_deg"]).between(5, 25).all()
    # Faster groups flex the knee more in swing.
    assert hip.loc["very_fast", "knee_swing_flexion_deg"] > hip.loc["very_slow", "knee_swing_flexion_deg"]


def test_compare_with_published_running():
    """At 3.2 m/s Table 2's thigh flexion (as printed) is over 20 deg above both measured subjects."""
    compared = running.compare_with_published(running.measured_extrema())
    row = compared[(compared["parameter"] == "hip_flexion_deg") & np.isclose(compared["speed_mps"], 3.2)]
    assert len(row) == 1
    assert row.iloc[0]["published"] == pytest.approx(-1.47 * 3.2**2 + 21.805 * 3.2 + 22.841, rel=1e-9)
    assert row.iloc[0]["published"] > row.iloc[0]["measured_max"] + 20


def test_run_audit_reports_the_errata():
    """The unit misprints and the knee stance label swaps of Tables 1 and 2 are errors."""
    findings = run_audit().findings_frame().set_index("id")
    for finding_id in ("units.table1.speed_unit", "units.table1.step_frequency_unit",
                       "labels.table1.knee_stance_swap", "labels.table2.knee_stance_swap"):
        assert findings.loc[finding_id, "severity"] == "error", finding_id


def test_motor_requirements_vs_speed_rise_with_speed():
    """Peak knee velocity (deg/s) running fast is over twice that walking slowly (trajectories notebook)."""
    model = GaitModel.load()
    top = max(model.speed_domain_mps(population="adult", gait=g)[1] for g in model.gaits(population="adult"))
    low = model.speed_domain_mps(population="adult", gait="walk")[0]
    table = trajectory.motor_requirements_vs_speed(model, np.linspace(low, top, 6), population="adult").to_frame()
    assert np.isfinite(table.select_dtypes("number").to_numpy()).all()
    knee = table[table["joint"] == "knee"].sort_values("speed_mps")
    assert len(knee) == 6
    assert knee["peak_velocity_dps"].iloc[-1] > 2 * knee["peak_velocity_dps"].iloc[0]
