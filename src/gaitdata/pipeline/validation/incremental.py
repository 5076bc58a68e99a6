"""One coefficient document per held-out unit, recomputing only what the unit changes.

The validation rebuilds the whole document once per held-out unit (`compare.model_without`), but
a unit changes only what its own study feeds: a Schreiber subject the adult walking fits and the
arm, a Hamner runner the running fits, and not the published set, the other studies' fits or
the files' checks. Inside `IncrementalBuilds` every function of the loaders
(`gaitdata.pipeline.sources`), the file checks (`integrity`), `measured` and the models
(`gaitdata.pipeline.models`) is memoised with what it read: the studies whose loaders it (or
anything it called) used. A result is reused while none of those studies has a unit held out
other than when it was computed (`held_out` says which, `holding_out`), and recomputed otherwise;
a caller always gets its own copy. So the first document is built in full and every later one
recomputes the held-out study's fits alone, and the documents are the same, byte for byte, as
those built from scratch (a test compares them).

Calls whose arguments cannot be keys (a table, an array) are not memoised; what they call is, and
so are the pure functions of `BY_CONTENT` (the fits, the arm's errors over a grid of lags), keyed
by the content of their arguments (`content_key`): an unchanged study's points give the same fits
in every document (the adult walking extrema while a walking group is held out, a curve's arm
errors while another subject is), and a fit repeated within a document (a step form tried alone
after it was tried among all) is computed once. Study constants that the held-out patches change
(`units.HELD_OUT_CONSTANTS`, e.g. Schwartz 2008's speed groups) count as read by every function
whose code names them.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import functools
import inspect
import pickle
import sys
import types

import numpy as np

from . import units as data

__all__ = ["BY_CONTENT", "IncrementalBuilds", "active", "content_key", "holding_out"]

#: Packages and modules whose functions are memoised (the loaders are those of `SOURCES`).
SOURCES = "gaitdata.pipeline.sources"
MEMOISED = (SOURCES, "gaitdata.pipeline.integrity", "gaitdata.pipeline.measured", "gaitdata.pipeline.models")
#: Module -> functions memoised by the content of their arguments (`content_key`). Each is pure in
#: them: its result depends on its arguments' values alone (and on the loaders it calls, tracked as
#: for every memoised function), and it changes none of them.
BY_CONTENT = {
    "gaitdata.pipeline.fitting.polynomial": ("fit_polynomial", "t_quantile"),
    "gaitdata.pipeline.fitting.selection": ("fit_by_cross_validation", "fit_pooled_or_population_term",
                                            "population_offset_test", "_population_cv", "_solve"),
    "gaitdata.pipeline.models.arm": ("lag_rmses",),
    "gaitdata.pipeline.models.walking": ("_adult_walk", "_child_walk"),
}

_ACTIVE: list["IncrementalBuilds"] = []


def active() -> "IncrementalBuilds | None":
    """The innermost `IncrementalBuilds` in use, or None."""
    return _ACTIVE[-1] if _ACTIVE else None


@contextlib.contextmanager
def holding_out(unit: data.Unit | None):
    """Tell the active `IncrementalBuilds` (if any) which rows of which studies are held out while inside."""
    builds = active()
    if builds is None:
        yield
        return
    previous = builds.state
    builds.state = {} if unit is None else {source: drop for source, drop in unit.drop.items()}
    try:
        yield
    finally:
        builds.state = previous


def content_key(value):
    """A hashable key equal for arguments of equal content (type, dtype, shape and every bit).

    Arrays by their bytes and layout (object arrays, tables and series by their pickle, which
    rebuilds them exactly), dataclasses, sequences and dicts item by item, floats by their exact bits (``-0.0``
    is not ``0.0``, ``1.0`` is not ``1``). Two keys are equal only when the values are; values
    that are equal but built differently may get two keys (a recomputation, never a wrong result).
    """
    if isinstance(value, np.ndarray):
        if value.dtype.hasobject:
            return (type(value), "object", pickle.dumps(value, protocol=5))
        # The layout too: the same numbers in another memory order may round differently downstream.
        return (type(value), value.dtype.str, value.shape, value.strides, value.tobytes())
    if isinstance(value, float):
        return (type(value), value.hex())
    if isinstance(value, (str, int, bytes, type(None))):  # bool is an int: its type keeps it apart
        return (type(value), value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value), tuple(content_key(getattr(value, f.name)) for f in dataclasses.fields(value)))
    if isinstance(value, (tuple, list)):
        return (type(value), tuple(content_key(v) for v in value))
    if isinstance(value, dict):
        return (type(value), tuple((content_key(k), content_key(v)) for k, v in value.items()))
    if isinstance(value, np.generic):
        return (type(value), value.tobytes())
    return (type(value), pickle.dumps(value, protocol=5))  # tables and series (attrs included)


_ATOMS = (float, int, str, bytes, bool, type(None))


def _copy(value):
    """A copy of a memoised result the caller may change: `copy.deepcopy`, quicker for flat tuples.

    A tuple of numbers, strings and numeric arrays (the fits' least squares, a curve's errors over
    its lags) is copied item by item; anything else, or a tuple holding one array twice, deep-copied.
    """
    if type(value) is tuple:
        arrays = [v for v in value if type(v) is np.ndarray and not v.dtype.hasobject]
        if len(arrays) + sum(type(v) in _ATOMS for v in value) == len(value) \
                and len({id(a) for a in arrays}) == len(arrays):
            return value if not arrays else tuple(v.copy(order="K") if type(v) is np.ndarray else v for v in value)
    return copy.deepcopy(value)


def _names_in(code: types.CodeType) -> set[str]:
    """Every name a function's code (and the code nested in it) looks up."""
    names = set(code.co_names)
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            names |= _names_in(constant)
    return names


class IncrementalBuilds:
    """Memoised pipeline functions for a run of held-out rebuilds (a context manager)."""

    def __init__(self):
        self.state: dict = {}                     # study -> what of it is held out now
        self._entries: dict = {}                  # call key -> [(((study, state), ...), result)]
        self._frames: list[set[str]] = []         # the studies read by each memoised call running
        self._patches: list[tuple] = []
        self.hits = self.misses = 0

    def __enter__(self) -> "IncrementalBuilds":
        import gaitdata.pipeline.export  # noqa: F401 - every module the document is built from is loaded

        wrappers = {}
        for module in self._modules(MEMOISED):
            for function in vars(module).values():
                if inspect.isfunction(function) and function.__module__ == module.__name__:
                    wrappers[id(function)] = self._memoised(function, self._reads(module, function))
        for name, functions in BY_CONTENT.items():
            module = sys.modules[name]
            for function in (getattr(module, f) for f in functions):
                wrappers[id(function)] = self._memoised(function, self._reads(module, function), by_content=True)
        for module in self._modules(("gaitdata.pipeline",)):
            for name, value in list(vars(module).items()):
                if id(value) in wrappers and inspect.isfunction(value):
                    self._patches.append((module, name, value))
                    setattr(module, name, wrappers[id(value)])
        _ACTIVE.append(self)
        return self

    def __exit__(self, *exc) -> None:
        _ACTIVE.remove(self)
        for module, name, original in reversed(self._patches):
            setattr(module, name, original)
        self._patches.clear()

    @staticmethod
    def _modules(prefixes) -> list[types.ModuleType]:
        return [m for name, m in sorted(sys.modules.items())
                if m is not None and any(name == p or name.startswith(p + ".") for p in prefixes)]

    @staticmethod
    def _reads(module: types.ModuleType, function) -> frozenset[str]:
        """The studies a function reads by itself: its own, for a loader; those whose patched constants it names."""
        own = {module.__name__.rsplit(".", 1)[1]} if module.__name__.startswith(SOURCES + ".") else set()
        names = _names_in(function.__code__)
        own |= {study for study, constants in data.HELD_OUT_CONSTANTS.items() if names & set(constants)}
        return frozenset(own)

    def _note(self, studies) -> None:
        if self._frames:
            self._frames[-1].update(studies)

    def _memoised(self, function, reads: frozenset[str], *, by_content: bool = False):
        @functools.wraps(function)
        def call(*args, **kwargs):
            key = (function, args, tuple(sorted(kwargs.items())))
            try:
                entries = self._entries.setdefault(key, [])
            except TypeError:  # a table or an array among the arguments: by content, or call through
                if not by_content:
                    self._note(reads)
                    return function(*args, **kwargs)
                entries = self._entries.setdefault(
                    (function, content_key(args), content_key(tuple(sorted(kwargs.items())))), [])
            for studies, result in entries:
                if all(self.state.get(study) == held for study, held in studies):
                    self.hits += 1
                    self._note(study for study, _ in studies)
                    return _copy(result)
            self.misses += 1
            self._frames.append(set(reads))
            try:
                result = function(*args, **kwargs)
            finally:
                studies = self._frames.pop()
            self._note(studies)
            try:
                kept = _copy(result)
            except (TypeError, copy.Error):  # a result that cannot be copied is not kept
                return result
            entries.append((tuple((study, self.state.get(study)) for study in sorted(studies)), kept))
            return result

        return call
