"""Helpers every C generator shares: number literals, arrays, templates, comments, names.

The C files are generated deterministically (the same table gives the same bytes): numbers are
written with a fixed format (float32 values with 9 significant digits and an ``f`` suffix, so
that ``-Wfloat-conversion`` has nothing to say; integers as they are), templates are filled by
plain ``@NAME@`` substitution, and nothing depends on the time, the host or the compiler.
"""

from __future__ import annotations

import json
import re

import numpy as np

from ..errors import InputValueError

__all__ = ["float_literal", "float_array", "int_array", "fill", "comment_block", "guard_name", "C_FLAGS",
           "C_FLAGS_TEXT"]

#: The warnings every generated file compiles clean with (C99), as the tests compile them.
C_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wdouble-promotion",
           "-Wfloat-conversion")
C_FLAGS_TEXT = " ".join(C_FLAGS)
_PER_LINE = 8


def float_literal(value: float) -> str:
    """A float32 value as a C float literal that reads back to the same float32 (``1.5f``, ``0.0f``)."""
    number = float(np.float32(value))
    if not np.isfinite(number):
        raise InputValueError(f"cannot write {value!r} into a C table: not a finite number")
    text = "%.9g" % number
    if not any(c in text for c in ".e"):
        text += ".0"
    return text + "f"


def float_array(declaration: str, values) -> str:
    """``const float DECLARATION = {...};``, eight values a line; a 2-D array as braced rows."""
    array = np.asarray(values, dtype=np.float64)
    if array.ndim > 1:
        rows = array.reshape(-1, array.shape[-1])
        body = ",\n    ".join("{" + _lines(row, ",\n     ") + "}" for row in rows)
    else:
        body = _lines(array.ravel(), ",\n    ")
    return f"const float {declaration} = {{\n    " + body + "\n};\n"


def _lines(flat: np.ndarray, separator: str) -> str:
    return separator.join(", ".join(float_literal(v) for v in flat[i:i + _PER_LINE])
                          for i in range(0, flat.size, _PER_LINE))


def int_array(ctype: str, declaration: str, values) -> str:
    """``const CTYPE DECLARATION = {...};`` with integers, twelve a line."""
    flat = np.asarray(values).ravel().tolist()
    lines = [", ".join(str(int(v)) for v in flat[i:i + 12]) for i in range(0, len(flat), 12)]
    return f"const {ctype} {declaration} = {{\n    " + ",\n    ".join(lines) + "\n};\n"


def fill(template: str, **values) -> str:
    """``template`` with every ``@NAME@`` replaced by ``values[NAME]``; an unknown or unused name is an error."""
    used = set()

    def replace(match):
        name = match.group(1)
        if name not in values:
            raise KeyError(f"template placeholder @{name}@ has no value")
        used.add(name)
        return str(values[name])

    out = re.sub(r"@([A-Z_][A-Z0-9_]*)@", replace, template)
    unused = set(values) - used
    if unused:
        raise KeyError(f"values given for no placeholder: {sorted(unused)}")
    return out


def comment_block(lines: list, metadata: dict | None = None) -> str:
    """A C block comment of ``lines`` (and the metadata as indented JSON); ``*/`` inside is broken up."""
    text = list(lines)
    if metadata is not None:
        text += ["Metadata (JSON):"] + json.dumps(metadata, indent=1, sort_keys=False).splitlines()
    body = "".join(f" * {line}".rstrip() + "\n" for line in text).replace("*/", "* /")
    return "/*\n" + body + " */\n"


def guard_name(stem: str) -> str:
    """An include guard from a file stem: ``GAITDATA_<STEM>_H`` in upper case, other characters as ``_``."""
    return "GAITDATA_" + re.sub(r"[^A-Za-z0-9]", "_", stem).upper() + "_H"
