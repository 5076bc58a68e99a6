"""The figure writer (`figures.style`) and what a few figures must say."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from gaitdata.pipeline.models import walking as refit
from gaitdata.pipeline.report.figures import children as children_figures
from gaitdata.pipeline.report.figures import running as running_figures
from gaitdata.pipeline.report.figures import steps, style

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def test_saved_figures_are_deterministic(tmp_path):
    groups = refit.adult_walking_step_groups()
    first = style.save(steps.figure1_steps_vs_speed(groups), "f", directory=tmp_path / "a")
    second = style.save(steps.figure1_steps_vs_speed(groups), "f", directory=tmp_path / "b")
    assert first.path.read_bytes() == second.path.read_bytes()
    data, metadata = first._repr_png_()
    assert data[:8] == PNG_SIGNATURE and metadata["alt"]  # the notebook page's alt text rides in the metadata
    assert repr(first) == "<figure saved as figures/f.png>"  # no absolute path in executed notebooks


def test_a_saved_figure_carries_its_caption_as_alt_text(tmp_path):
    from gaitdata.pipeline.report import captions

    groups = refit.adult_walking_step_groups()
    saved = style.save(steps.figure1_steps_vs_speed(groups), "figure1_steps_vs_speed", directory=tmp_path)
    assert saved._repr_png_()[1]["alt"] == captions.alt_text("figure1_steps_vs_speed")
    assert captions.FIGURES["figure1_steps_vs_speed"].title in saved.alt


def test_saved_figure_has_the_fixed_dpi_and_size(tmp_path):
    fig, _ = style.new_figure(5.0, 2.0)
    path = style.save(fig, "size", directory=tmp_path).path
    header = path.read_bytes()[16:24]  # IHDR width and height, big-endian
    width, height = int.from_bytes(header[:4], "big"), int.from_bytes(header[4:], "big")
    assert (width, height) == (5 * style.DPI, 2 * style.DPI)


@pytest.mark.parametrize("name", ["", "a/b", "figure.png"])
def test_a_figure_name_must_be_a_bare_stem(tmp_path, name):
    fig, _ = style.new_figure(2, 2)
    with pytest.raises(ValueError, match="bare file stem"):
        style.save(fig, name, directory=tmp_path)


def test_save_table_writes_six_significant_digits_without_index(tmp_path):
    path = style.save_table(pd.DataFrame({"x_m": [1 / 3, 2.0]}), "t", directory=tmp_path)
    assert path.read_text() == "x_m\n0.333333\n2\n"
    with pytest.raises(ValueError, match="bare file stem"):
        style.save_table(pd.DataFrame(), "t.csv", directory=tmp_path)


def test_legend_below_lists_each_label_once_in_order_of_use():
    fig, axes = style.new_figure(4, 3, 1, 2)
    for ax in axes[0]:
        ax.plot([0, 1], [0, 1], label="shared")
    axes[0, 1].plot([0, 1], [1, 0], label="right only")
    style.legend_below(fig, axes[0])
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["shared", "right only"]


def test_figure12_labels_every_curve_and_prints_the_statement():
    frame = pd.DataFrame({"speed_mps": [2.0, 3.0], "step_length_m": [0.8, 1.0],
                          "step_frequency_steps_per_s": [2.6, 3.0]})
    curves = {"curve A — DERIVED": frame, "curve B — DERIVED": frame}
    fig = children_figures.figure12_children_running(curves, "what is offered")
    assert [t.get_text() for t in fig.legends[0].get_texts()] == list(curves)
    assert "what is offered" in fig.get_suptitle()
    cadence = fig.axes[1].get_lines()[0].get_ydata()
    np.testing.assert_allclose(cadence, [156.0, 180.0])  # steps/s x 60 = steps/min


def test_figure12_says_which_curves_to_use():
    frame = pd.DataFrame({"speed_mps": [2.0, 3.0], "step_length_m": [0.8, 1.0],
                          "step_frequency_steps_per_s": [2.6, 3.0]})
    curves = {"offered": frame, "scaled Table 2": frame}
    fig = children_figures.figure12_children_running(curves, "what is offered", use=["offered"],
                                                     advice="Use the solid curves.")
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["USE: offered", "comparison only: scaled Table 2"]
    chosen, other = fig.axes[1].get_lines()[:2]
    assert chosen.get_linestyle() == "-" and other.get_linestyle() == ":"
    assert "Use the solid curves." in fig.get_suptitle()


def test_running_published_curves_are_solid_only_where_table2_was_fitted():
    data = running_figures.RunningFigureData()
    fig = running_figures.figure6(data)
    solid, dotted = fig.axes[0].get_lines()[:2]
    x = solid.get_xdata()
    lo, hi = 3.2, 9.0  # the run model's printed domain (no recovered reads given)
    inside = (x >= lo) & (x <= hi)
    assert np.isfinite(solid.get_ydata()[inside]).all() and np.isnan(solid.get_ydata()[~inside]).all()
    assert np.isfinite(dotted.get_ydata()[~inside]).all() and dotted.get_linestyle() == ":"
    # dotted inside only at the first and last fitted sample, where it joins the solid part
    assert np.flatnonzero(inside & np.isfinite(dotted.get_ydata())).tolist() == [np.flatnonzero(inside)[0],
                                                                                np.flatnonzero(inside)[-1]]


def test_figure9_draws_both_readings_of_table2_extension():
    fig = running_figures.figure9(running_figures.RunningFigureData())
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any("signed angle" in label for label in labels)
    assert any("magnitude" in label for label in labels)


def test_figure2_draws_what_the_library_gives_with_its_prediction_band():
    from gaitdata import GaitModel
    from gaitdata.pipeline.report import summaries

    model = GaitModel.load()
    leg = refit.adult_reference_leg_length_m()["leg_length_m"]
    groups = refit.adult_walking_step_groups(leg_length_m=leg)
    curves = summaries.model_step_curves(model, points=7)
    fig = steps.figure2_step_functions(groups, refit.fit_steps(groups), leg, model_curves=curves)
    line = next(ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("coefficient JSON refit"))
    speeds = np.asarray(line.get_xdata(), dtype=float)
    expected = model.params(speeds, population="adult", gait="walk")
    np.testing.assert_allclose(line.get_ydata(), expected["step_length_m"], rtol=1e-12)
    lo, hi = expected.prediction_intervals["step_length_m"]
    assert (np.asarray(lo) < line.get_ydata()).all() and (line.get_ydata() < np.asarray(hi)).all()
    lo_mps, hi_mps = model.speed_domain_mps(population="adult", gait="walk")
    assert speeds.min() == pytest.approx(lo_mps) and speeds.max() == pytest.approx(hi_mps)


@pytest.fixture(scope="module")
def running_data():
    return running_figures.RunningFigureData()


def _legend_texts(fig) -> list[str]:
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


@pytest.mark.parametrize("number", [6, 7, 8, 9, 10])
def test_running_figures_name_every_runner_and_each_fits_degree(running_data, number):
    """One marker shape per runner, each named with his height; a refit's label names its degree (0 constant)."""
    fig = getattr(running_figures, f"figure{number}")(running_data)
    texts = _legend_texts(fig)
    runners = running_data.measured.drop_duplicates("subject")
    for row in runners.itertuples(index=False):
        assert f"runner {row.subject} ({row.height_m:.2f} m)" in texts, (number, row.subject)
    assert len({running_data.marker(s) for s in running_data.runners}) == len(runners)
    refits = [t for t in texts if t.startswith("refit (") and "n=" in t]
    assert refits and all(t.split("(")[1].split(",")[0] in running_figures.DEGREE_NAMES.values() for t in refits)


def test_figure7_names_each_knee_fit_by_its_degree(running_data):
    """The four knee fits' labels say constant, linear or quadratic as the fit's degree is (not always quadratic)."""
    texts = _legend_texts(running_figures.figure7(running_data))
    for name in ("knee_stance_flexion_deg", "knee_stance_extension_deg", "knee_swing_flexion_deg",
                 "knee_swing_extension_deg"):
        fit = running_data.fits[name].fit
        label = running_figures._KNEE_LABELS[name]
        expected = f"refit ({running_figures.degree_name(fit.degree)}, n={fit.n}): {label}"
        assert expected in texts, (name, [t for t in texts if t.endswith(label)])


def test_the_running_statement_counts_the_data_drawn(running_data):
    """The figures' note says as many runners, points and speeds as the table they draw, whatever it holds."""
    text = running_figures.data_statement(running_data.measured)
    measured = running_data.measured
    assert f"{measured['subject'].nunique()} runners" in text and f"{len(measured)} subject x speed means" in text
    fewer = measured[measured["subject"].isin(sorted(measured["subject"].unique())[:3])]
    fewer = fewer[fewer["speed_mps"] < 5]
    other = running_figures.data_statement(fewer)
    assert "3 runners" in other and f"{len(fewer)} subject x speed means" in other and "5 m/s" not in other


def test_the_figure_check_finds_text_below_8_pt():
    from gaitdata.pipeline.report.figures import check

    fig, axes = style.new_figure(4, 3)
    ax = axes[0, 0]
    ax.plot([0, 1], [0, 1], label="a line")
    ax.set_xlabel("speed (m/s)")
    ax.set_ylabel("step length (m)")
    ax.legend(fontsize=7, loc="lower right")
    assert [p.kind for p in check.check_figure(fig)] == ["small-text"]
    ax.legend(fontsize=check.MIN_FONT_PT, loc="lower right")
    assert check.check_figure(fig) == []


def test_figure11_draws_each_childs_json_curve_in_its_own_style():
    """The coefficient JSON's curves of the two children are told apart (not two identical black dotted entries)."""
    from gaitdata import GaitModel
    from gaitdata.pipeline.report import children
    from gaitdata.pipeline.report.figures import children as children_figures
    from gaitdata.pipeline.sources import schwartz2008

    legs = children.child_leg_lengths_m()
    curves = children.child_walking_curves(GaitModel.load(), legs)
    fig = children_figures.figure11_children_walking(schwartz2008.dimensionless_parameters(),
                                                     refit.fit_steps(refit.children_step_groups()), legs,
                                                     model_curves=curves)
    lines = [ln for ln in fig.axes[2].get_lines() if ln.get_label() in curves]
    assert len(lines) == len(curves) == 2
    assert len({(ln.get_color(), ln.get_linestyle()) for ln in lines}) == 2


def _busy_figure():
    """Two panels under constrained layout: one of equal aspect, a 'best' legend, a suptitle, long tick labels."""
    fig, axes = style.new_figure(7.0, 3.2, 1, 2)
    x = np.linspace(0.0, 2.0 * np.pi, 400)
    axes[0, 0].plot(x, np.sin(x), label="sin")
    axes[0, 0].plot(x, np.cos(3 * x), label="cos 3x")
    axes[0, 0].legend(loc="best")
    axes[0, 0].set(xlabel="phase (rad)", ylabel="value (1)", title="a panel")
    axes[0, 1].plot(np.cos(x), np.sin(x) * 0.5)
    axes[0, 1].set_aspect("equal")
    axes[0, 1].set(xlabel="x (m)", ylabel="a long label of y (m)")
    fig.suptitle("write_png against savefig")
    return fig


def test_write_png_gives_savefig_bytes_and_keeps_the_layout_engine(tmp_path):
    """The layout run alone then one draw (`style.write_png`) writes the PNG ``savefig`` writes, bit for bit."""
    reference, fig = _busy_figure(), _busy_figure()
    reference.savefig(tmp_path / "savefig.png", dpi=style.DPI, format="png", metadata={"Software": None})
    engine = fig.get_layout_engine()
    style.write_png(fig, tmp_path / "write_png.png")
    assert (tmp_path / "write_png.png").read_bytes() == (tmp_path / "savefig.png").read_bytes()
    assert fig.get_layout_engine() is engine
