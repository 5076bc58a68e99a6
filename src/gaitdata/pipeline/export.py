"""Build the coefficient JSON from ``data/raw`` and write it with its JSON Schema.

The layout is described in `gaitdata.document` (the runtime side: canonical form, hashes,
reading). This module holds what only the pipeline needs: the builder, the writer and the JSON
Schema (draft 2020-12), checked with jsonschema by `validate_with_schema`.
"""

from __future__ import annotations

import functools
from pathlib import Path

from .. import document as _document
from .._atomic import atomic_group, ensure_directory, same_file
from .._version import __version__
from ..errors import CoefficientFileError, InputValueError
from . import integrity, paths
from .models import published, walking
from .models.templates import template_shapes

__all__ = ["SCHEMA", "build_document", "export", "validate_with_schema"]


def build_document() -> dict:
    """Build the whole document from ``data/raw`` (every input sha256-verified)."""
    manifest = integrity.verify_all()
    models = {"yi2013": published.model_set(), "refit": walking.model_set()}
    reference = walking.adult_reference_leg_length_m()
    for gait in models["yi2013"]["populations"]["adult"].values():
        gait["reference_leg_length_m"] = reference["leg_length_m"]
        gait["reference_leg_length_source"] = reference["source"]
    models["yi2013"]["leg_length_to_height_ratio"] = models["refit"]["leg_length_to_height_ratio"]
    document = {
        "format": _document.FORMAT_ID,
        "schema_version": _document.SCHEMA_VERSION,
        "values_version": _document.VALUES_VERSION,
        "written_by": {"package": "gaitdata", "version": __version__},
        "inputs": [{"path": path, "sha256": digest} for path, digest in sorted(manifest.items())],
        "default_model": "refit",
        "models": models,
        # Measured curve shapes the trajectory planner warps onto the control points, so that
        # planning needs this file alone (`gaitdata.pipeline.models.templates.template_shapes`).
        "trajectory_templates": template_shapes(),
    }
    document = _document.canonical_numbers(document)
    document["content_sha256"] = _document.content_hash(document)
    return document


def export(out: Path | None = None, *, schema_out: Path | None = None,
           scenarios_out: Path | None = None) -> Path:
    """Build the document and write it, its JSON Schema and the presets' data; return the path of the document.

    The schema (``gaitdata-coefficients.schema.json``) and the presets' data
    (``gaitdata-scenarios.json``, `gaitdata.pipeline.presets`) go beside the document unless
    ``schema_out`` / ``scenarios_out`` say otherwise. The three files are written to temporary files
    first and renamed into place only when all three are complete, so that a failure leaves the
    previous three as they were; three paths that are not three different files are refused before
    anything is fitted.

    Parameters
    ----------
    out : Path, optional
        Default: ``data/fitted/gaitdata-coefficients.json`` of the checkout.
    schema_out, scenarios_out : Path, optional
        Default: beside ``out``.

    Returns
    -------
    Path

    Raises
    ------
    InputValueError
        Two of the three paths name the same file.
    """
    from .presets import SCENARIOS_FILENAME, build_scenarios_document

    out = Path(out) if out is not None else paths.fitted_dir() / _document.COEFFICIENTS_FILENAME
    schema_out = Path(schema_out) if schema_out is not None else out.parent / _document.SCHEMA_FILENAME
    scenarios_out = Path(scenarios_out) if scenarios_out is not None else out.parent / SCENARIOS_FILENAME
    _refuse_collisions({"the coefficient file": out, "its JSON Schema": schema_out,
                        "the presets' data": scenarios_out})
    ensure_directory(out.parent)
    document = build_document()
    validate_with_schema(document)
    scenarios = _document.canonical_bytes(build_scenarios_document())
    with atomic_group([schema_out, out, scenarios_out], "wb") as (schema_handle, handle, scenarios_handle):
        schema_handle.write(_document.canonical_bytes(SCHEMA))
        handle.write(_document.canonical_bytes(document))
        scenarios_handle.write(scenarios)
    return out


def _refuse_collisions(targets: dict) -> None:
    """Refuse (one line) two of the exported files at one path: one would overwrite the other."""
    named = list(targets.items())
    for k, (name, path) in enumerate(named):
        for other_name, other in named[:k]:
            if Path(path).resolve() == Path(other).resolve() or same_file(path, other):
                raise InputValueError(f"export: {name} and {other_name} would both be written to {path}; "
                                      f"the three exported files need three paths (give --out another name than "
                                      f"{Path(path).name})")


def validate_with_schema(document, *, path: Path | str = "<document>", allow_unreleased_values: bool = False) -> None:
    """`gaitdata.document.validate` and then the full JSON Schema check (jsonschema).

    ``allow_unreleased_values`` as `gaitdata.document.validate` (values that are not a release's).

    Raises
    ------
    CoefficientFileError
        Naming where in the document the problem is.
    """
    _document.validate(document, path=path, allow_unreleased_values=allow_unreleased_values)
    # What `jsonschema.validate` does, with the schema checked against its meta-schema once per process
    # (half the time of a check) rather than once per document.
    from jsonschema.exceptions import best_match

    exc = best_match(_schema_validator().iter_errors(document))
    if exc is not None:
        where = "/".join(str(p) for p in exc.absolute_path) or "(top level)"
        raise CoefficientFileError(f"{path}: does not match the coefficient schema at {where}: {exc.message}") from None


@functools.cache
def _schema_validator():
    """The jsonschema validator of `SCHEMA` (its draft), the schema checked against the meta-schema first."""
    import jsonschema  # imported here: it is slow to import and only this check needs it

    cls = jsonschema.validators.validator_for(SCHEMA)
    cls.check_schema(SCHEMA)
    return cls(SCHEMA)


_NUMBER_OR_NULL = {"type": ["number", "null"]}
_PARAMETER = {
    "type": "object",
    "required": [
        "form", "variable", "variable_unit", "unit", "scaling", "definition",
        "coefficient_order", "coefficients", "sources",
    ],
    "properties": {
        "form": {"const": "polynomial"},
        "variable": {"enum": ["speed_mps", "dimensionless_speed"]},
        "variable_unit": {"type": "string"},
        "unit": {"enum": ["m", "steps/s", "deg", "%cycle", "1"]},
        "scaling": {"enum": ["length", "frequency", "none"]},
        "definition": {"type": "string"},
        "coefficient_order": {"const": "ascending"},
        "coefficients": {"type": "array", "items": {"type": "number"}, "minItems": 1},
        "domain": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
        "statistics": {
            "type": "object",
            "required": ["n", "r_squared", "residual_standard_error", "covariance"],
            "properties": {
                "n": {"type": "integer", "minimum": 1},
                "r_squared": _NUMBER_OR_NULL,
                "residual_standard_error": _NUMBER_OR_NULL,
                "covariance": {"type": "array", "items": {"type": "array", "items": _NUMBER_OR_NULL}},
            },
        },
        "sources": {"type": "array", "items": {"type": "string"}, "minItems": 1},
        "prediction": {
            "type": "object",
            "required": ["level", "t_quantile", "residual_sd", "covariance", "n_units", "units", "method"],
            "properties": {
                "level": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1},
                "t_quantile": {"type": "number", "exclusiveMinimum": 0},
                "dof": {"type": "integer", "minimum": 1},
                "residual_sd": {"type": "number", "minimum": 0},
                "covariance": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}},
                "n_units": {"type": "integer", "minimum": 1},
                "units": {"enum": ["subjects", "groups"]},
                "method": {"type": "string"},
                "interval_for": {"type": "string"},
            },
        },
        "errata": {"type": "array", "items": {"type": "string"}},
        "corrections": {"type": "array", "items": {"type": "string"}},
    },
}
_GAIT = {
    "type": "object",
    "required": ["speed_domain_mps", "reference_leg_length_m", "parameters"],
    "properties": {
        "speed_domain_mps": {
            "type": "array", "items": {"type": "number", "exclusiveMinimum": 0},
            "minItems": 2, "maxItems": 2,
        },
        "reference_leg_length_m": {"type": "number", "exclusiveMinimum": 0},
        "parameters": {"type": "object", "additionalProperties": _PARAMETER, "minProperties": 1},
    },
}
_MODEL_SET = {
    "type": "object",
    "required": ["description", "populations"],
    "properties": {
        "description": {"type": "string"},
        "populations": {
            "type": "object",
            "propertyNames": {"enum": ["adult", "child"]},
            "additionalProperties": {
                "type": "object",
                "propertyNames": {"enum": ["walk", "run"]},
                "additionalProperties": _GAIT,
            },
        },
    },
}
#: JSON Schema (draft 2020-12) of the coefficient document; written beside it by `export`.
SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "$id": "https://gaitdata.invalid/schema/gaitdata-coefficients-1.json",
    "title": "gaitdata coefficient file",
    "type": "object",
    "required": [
        "format", "schema_version", "values_version", "written_by", "inputs",
        "content_sha256", "default_model", "models",
    ],
    "properties": {
        "format": {"const": _document.FORMAT_ID},
        "schema_version": {"type": "string", "pattern": r"^\d+\.\d+\.\d+$"},
        "values_version": {"type": "string", "pattern": r"^\d+\.\d+\.\d+$"},
        "written_by": {
            "type": "object",
            "required": ["package", "version"],
            "properties": {"package": {"const": "gaitdata"}, "version": {"type": "string"}},
        },
        "inputs": {
            "type": "array",
            "items": {
                "type": "object",
                "required": ["path", "sha256"],
                "properties": {
                    "path": {"type": "string"},
                    "sha256": {"type": "string", "pattern": "^[0-9a-f]{64}$"},
                },
            },
        },
        "content_sha256": {"type": "string", "pattern": "^[0-9a-f]{64}$"},
        "default_model": {"enum": ["refit", "yi2013"]},
        "models": {
            "type": "object",
            "required": ["yi2013", "refit"],
            "additionalProperties": _MODEL_SET,
        },
        "trajectory_templates": {
            "type": "object",
            "required": ["format", "version", "gaits"],
            "properties": {
                "format": {"const": "gaitdata-trajectory-templates"},
                "version": {"type": "string", "pattern": r"^\d+\.\d+\.\d+$"},
                "gaits": {"type": "object", "propertyNames": {"enum": ["walk", "run"]}},
            },
        },
    },
}
