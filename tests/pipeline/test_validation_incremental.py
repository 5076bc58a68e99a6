"""The validation's rebuilds recompute only the held-out unit's study, and give the documents built from scratch."""

from __future__ import annotations

import sys
import types

import numpy as np
import pandas as pd
import pytest

from gaitdata import document
from gaitdata.pipeline import validation
from gaitdata.pipeline.export import build_document
from gaitdata.pipeline.fitting import polynomial
from gaitdata.pipeline.models import adult_walking, arm
from gaitdata.pipeline.sources import hamner2013_ik, schreiber2019
from gaitdata.pipeline.validation import incremental

# On test_validation's worker: its held-out documents (`held_out_document`, built from scratch) are the
# `scratch` ones here.
pytestmark = pytest.mark.xdist_group("held-out-documents")

#: One unit of each kind of study: an adult walker (adult walking, the arm, the children's arm), a
#: runner (running, its arm, the running templates), a children's group (a patched constant, the
#: templates), an adults' group (the adult walking steps alone; their other fits reused by content).
STUDIES = ("schreiber2019", "hamner2013_ik", "schwartz2008", "oberg1993")
#: Functions whose real computations the held-out builds count (`_spies`).
COUNTED = ((adult_walking, "fit_pooled_or_population_term"), (arm, "offset_and_gain"))


def _document(unit) -> bytes:
    with validation.held_out(unit):
        return document.canonical_bytes(build_document())


def _spies(monkeypatch) -> dict:
    """Count every real call of the `COUNTED` functions (patched where any pipeline module names them)."""
    counts = {name: 0 for _, name in COUNTED}
    for owner, name in COUNTED:
        original = getattr(owner, name)

        def spy(*args, _original=original, _name=name, **kwargs):
            counts[_name] += 1
            return _original(*args, **kwargs)

        for module in list(sys.modules.values()):
            if module is not None and module.__name__.startswith("gaitdata.pipeline") \
                    and getattr(module, name, None) is original:
                monkeypatch.setattr(module, name, spy)
    return counts


@pytest.fixture(scope="module")
def documents(held_out_document, study_units):
    """For each study's first unit: the document built from scratch and the one built incrementally.

    With, per held-out document, how many adult walking fits and arm least squares it computed.
    """
    units = {study: study_units(study)[0] for study in STUDIES}
    scratch = {study: held_out_document(study) for study in STUDIES}  # `model_without`, from scratch
    built, computed = {}, {}
    with pytest.MonkeyPatch.context() as monkeypatch:
        counts = _spies(monkeypatch)
        with incremental.IncrementalBuilds() as builds:
            everything = document.canonical_bytes(build_document())
            for study, unit in units.items():
                before = dict(counts)
                built[study] = _document(unit)
                computed[study] = {name: counts[name] - before[name] for name in counts}
            misses = builds.misses
            again = document.canonical_bytes(build_document())
            recomputed = builds.misses - misses
    return scratch, built, everything, again, recomputed, computed


@pytest.mark.parametrize("study", STUDIES)
def test_an_incremental_document_is_the_one_built_from_scratch(documents, study):
    """Byte for byte, and not the all-data document (the unit did leave the fit)."""
    scratch, built, everything, *_ = documents
    assert built[study] == scratch[study]
    assert built[study] != everything


def test_the_all_data_document_comes_back_from_the_memo(documents):
    """After the held-out builds, the all-data document is the first one again, every result reused."""
    _, _, everything, again, recomputed, _ = documents
    assert again == everything
    assert recomputed == 0


def test_a_held_out_unit_refits_only_what_its_points_change(documents):
    """A runner: no adult walking fit; an adults' group: the two step fits' forms alone, no extremum refitted.

    Without the memo by content every document refits every adult walking parameter (26 fits: the
    step forms, each alone again, and the 16 extrema), whichever study its unit is of.
    """
    computed = documents[-1]
    assert computed["hamner2013_ik"]["fit_pooled_or_population_term"] == 0
    steps = 2 * (1 + len(adult_walking.STEP_FORMS))  # each step parameter: all forms, then each form alone
    assert 0 < computed["oberg1993"]["fit_pooled_or_population_term"] <= steps


def test_a_walkers_arm_reuses_every_curves_errors_at_the_lags_tried_before(documents):
    """Holding out a walker recomputes less than one sweep of the coarse lag grid over the other curves.

    The other 16 curves' errors at the 121 coarse lags (and each curve's own search) are those of
    the all-data document: only a fine grid around a moved common lag is new (without the memo by
    content: 3,552 least squares).
    """
    coarse = np.arange(arm.LAG_SEARCH_PCT[0], arm.LAG_SEARCH_PCT[1] + 0.125, 0.25).size
    assert documents[-1]["schreiber2019"]["offset_and_gain"] < 16 * coarse


def test_content_keys_tell_apart_every_difference():
    """Equal content gives equal keys; a bit, a type, a dtype, a shape or a memory layout apart does not."""
    key = incremental.content_key
    x = np.linspace(0.0, 1.0, 12)
    assert key(x) == key(x.copy()) and hash(key(x)) == hash(key(x.copy()))
    nudged = x.copy()
    nudged[3] = np.nextafter(nudged[3], 2.0)
    assert key(nudged) != key(x)
    assert key(x.view(np.int64)) != key(x) and key(x.astype(np.float32)) != key(x)
    assert key(x.reshape(3, 4)) != key(x.reshape(4, 3))
    assert key(np.asfortranarray(x.reshape(3, 4))) != key(x.reshape(3, 4))
    assert len({key(0.0), key(-0.0), key(0), key(False), key(np.float64(0.0))}) == 5
    assert key(np.array(["a", "b"], dtype=object)) == key(np.array(["a", "b"], dtype=object))
    assert key(np.array(["a", "b"], dtype=object)) != key(np.array(["a", "c"], dtype=object))
    frame = pd.DataFrame({"speed_hat": x, "unit": [f"s{i % 3}" for i in range(12)]})
    assert key(frame) == key(frame.copy())
    changed = frame.copy()
    changed.loc[5, "speed_hat"] = 0.5
    assert key(changed) != key(frame)
    assert key({"a": [1.0, x]}) == key({"a": [1.0, x.copy()]}) != key({"a": (1.0, x)})


def test_a_function_memoised_by_content_computes_once_and_hands_out_copies():
    """Equal arrays are one computation; a caller's change to its result is its own; new content is computed."""
    x, y = np.array([0.3, 0.4, 0.5, 0.6]), np.array([1.0, 1.3, 1.4, 1.8])
    with incremental.IncrementalBuilds() as builds:
        first = polynomial.fit_polynomial(x, y, degree=1)
        first.coefficients[:] = 0.0
        misses, hits = builds.misses, builds.hits
        second = polynomial.fit_polynomial(x.copy(), y.copy(), degree=1)
        assert (builds.misses, builds.hits) == (misses, hits + 1)
        assert np.all(second.coefficients != 0.0)
        polynomial.fit_polynomial(x, y + 1e-12, degree=1)
        assert builds.misses == misses + 1


def test_results_are_reused_until_their_study_has_a_unit_held_out():
    """A loader's result is reused, a caller's change to it is its own, a held-out unit of its study is not served."""
    unit = next(u for u in validation.units("schreiber2019"))
    with incremental.IncrementalBuilds() as builds:
        first = schreiber2019.stride_parameters()
        first.loc[:, "speed_mps"] = -1.0               # the caller's copy
        hits = builds.hits
        second = schreiber2019.stride_parameters()
        assert builds.hits == hits + 1 and (second["speed_mps"] > 0).all()
        with validation.held_out(unit):
            subject = unit.drop["schreiber2019"][1][0]
            assert subject not in set(schreiber2019.stride_parameters()["subject"])
            runners = hamner2013_ik.stride_parameters()  # another study: reused
            assert not runners.empty
        assert subject in set(schreiber2019.stride_parameters()["subject"])


def test_a_patched_constant_counts_as_read(monkeypatch):
    """A function that names Schwartz 2008's speed groups, and calls no loader, depends on that study too."""
    probe = types.ModuleType("gaitdata.pipeline.models._probe")
    exec("from gaitdata.pipeline.sources import schwartz2008\n"
         "def groups():\n    return len(schwartz2008.SPEED_GROUPS)\n", probe.__dict__)
    monkeypatch.setitem(sys.modules, probe.__name__, probe)
    group = validation.units("schwartz2008")[0]
    with incremental.IncrementalBuilds():
        assert probe.groups() == 5
        with validation.held_out(group):
            assert probe.groups() == 4
        assert probe.groups() == 5


def test_the_functions_are_restored_afterwards():
    """Leaving the context puts every pipeline function back."""
    before = (schreiber2019.stride_parameters, build_document)
    with incremental.IncrementalBuilds():
        assert schreiber2019.stride_parameters is not before[0]
    assert (schreiber2019.stride_parameters, build_document) == before
    assert incremental.active() is None
