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

Calls whose arguments cannot be keys (a table, an array) are not memoised; what they call is.
Study constants that the held-out patches change (`units.HELD_OUT_CONSTANTS`, e.g. Schwartz
2008's speed groups) count as read by every function whose code names them.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import inspect
import sys
import types

from . import units as data

__all__ = ["IncrementalBuilds", "active", "holding_out"]

#: Packages and modules whose functions are memoised (the loaders are those of `SOURCES`).
SOURCES = "gaitdata.pipeline.sources"
MEMOISED = (SOURCES, "gaitdata.pipeline.integrity", "gaitdata.pipeline.measured", "gaitdata.pipeline.models")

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

    def _memoised(self, function, reads: frozenset[str]):
        @functools.wraps(function)
        def call(*args, **kwargs):
            key = (function, args, tuple(sorted(kwargs.items())))
            try:
                entries = self._entries.setdefault(key, [])
            except TypeError:  # a table or an array among the arguments: call through
                self._note(reads)
                return function(*args, **kwargs)
            for studies, result in entries:
                if all(self.state.get(study) == held for study, held in studies):
                    self.hits += 1
                    self._note(study for study, _ in studies)
                    return copy.deepcopy(result)
            self.misses += 1
            self._frames.append(set(reads))
            try:
                result = function(*args, **kwargs)
            finally:
                studies = self._frames.pop()
            self._note(studies)
            try:
                kept = copy.deepcopy(result)
            except (TypeError, copy.Error):  # a result that cannot be copied is not kept
                return result
            entries.append((tuple((study, self.state.get(study)) for study in sorted(studies)), kept))
            return result

        return call
