"""Fixtures shared by the pipeline's test files."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def study_units():
    """``study_units(study)``: `validation.units` of ``study``, made once per session (a fresh list each call).

    A runners' study takes 0.7-0.8 CPU-s (`units` reads and pools every runner's strides) and the held-out
    documents, the incremental builds and three tests of test_validation asked for the same units again;
    the tests read the units (`held_out`, `model_without`) and never change them.
    """
    from gaitdata.pipeline import validation

    made: dict[str, list] = {}

    def units(study: str) -> list:
        if study not in made:
            made[study] = validation.units(study)
        return list(made[study])

    return units


@pytest.fixture(scope="session")
def held_out_document(study_units):
    """``held_out_document(study)``: canonical bytes of the document `validation.model_without` builds
    without the first unit of ``study``, built from scratch once per session.

    test_validation (each unit's fits lack its points) and test_validation_incremental (the
    incremental build equals the one from scratch) check the same five documents; a build costs
    seconds. Both files carry ``pytestmark = pytest.mark.xdist_group("held-out-documents")``: one xdist
    group runs on one worker (tests/conftest.py), so each document is built once per run.
    """
    from gaitdata import document
    from gaitdata.pipeline import validation

    built: dict[str, bytes] = {}

    def build(study: str) -> bytes:
        if study not in built:
            built[study] = document.canonical_bytes(validation.model_without(study_units(study)[0]).document)
        return built[study]

    return build
