"""The validation's rebuilds recompute only the held-out unit's study, and give the documents built from scratch."""

from __future__ import annotations

import sys
import types

import pytest

from gaitdata import document
from gaitdata.pipeline import validation
from gaitdata.pipeline.export import build_document
from gaitdata.pipeline.sources import hamner2013_ik, schreiber2019
from gaitdata.pipeline.validation import incremental

# On test_validation's worker: its held-out documents (`held_out_document`, built from scratch) are the
# `scratch` ones here.
pytestmark = pytest.mark.xdist_group("held-out-documents")

#: One unit of each kind of study: an adult walker (adult walking, the arm, the children's arm), a
#: runner (running, its arm, the running templates), a children's group (a patched constant, the templates).
STUDIES = ("schreiber2019", "hamner2013_ik", "schwartz2008")


def _document(unit) -> bytes:
    with validation.held_out(unit):
        return document.canonical_bytes(build_document())


@pytest.fixture(scope="module")
def documents(held_out_document):
    """For each study's first unit: the document built from scratch and the one built incrementally."""
    units = {study: validation.units(study)[0] for study in STUDIES}
    scratch = {study: held_out_document(study) for study in STUDIES}  # `model_without`, from scratch
    with incremental.IncrementalBuilds() as builds:
        everything = document.canonical_bytes(build_document())
        built = {study: _document(unit) for study, unit in units.items()}
        misses = builds.misses
        again = document.canonical_bytes(build_document())
        recomputed = builds.misses - misses
    return scratch, built, everything, again, recomputed


@pytest.mark.parametrize("study", STUDIES)
def test_an_incremental_document_is_the_one_built_from_scratch(documents, study):
    """Byte for byte, and not the all-data document (the unit did leave the fit)."""
    scratch, built, everything, _, _ = documents
    assert built[study] == scratch[study]
    assert built[study] != everything


def test_the_all_data_document_comes_back_from_the_memo(documents):
    """After the held-out builds, the all-data document is the first one again, every result reused."""
    _, _, everything, again, recomputed = documents
    assert again == everything
    assert recomputed == 0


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
