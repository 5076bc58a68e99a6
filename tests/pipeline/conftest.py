"""Fixtures shared by the pipeline's test files."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def held_out_document():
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
            built[study] = document.canonical_bytes(validation.model_without(validation.units(study)[0]).document)
        return built[study]

    return build
