"""The standing tick's table read, kept: while the legs stand, a tick reads the same point with the same rates.

A table reader (`TableReader`, `CompactReader`) is a pure function of its arguments, so the read at
speed 0 is kept (one entry, keyed by the arguments' exact float64 bytes: a -0.0 or another NaN is
another key) and handed back as fresh lists (the controller changes its setpoint and feed-forward
lists in place). Standing ticks then skip the read, half their CPU; a walking tick pays one compare.
"""

from __future__ import annotations

import struct
from collections.abc import Callable


class KeptRead:
    """One reader call at speed 0 (its arguments' bytes and its lists, as tuples), answered again from memory."""

    __slots__ = ("_kept",)

    def __init__(self) -> None:
        self._kept: tuple = (None, ())

    def read(self, numbers: tuple, compute: Callable[..., tuple], *arguments) -> tuple:
        """``compute(*arguments)`` (a tuple of lists), kept: the same ``numbers``, bit for bit, give copies of them.

        ``numbers`` are the floats the read depends on (its arguments, unpacked). The key and its lists are one
        attribute, replaced whole: a reader shared by controllers in two threads never pairs a key with
        another key's lists.
        """
        key = struct.pack(f"{len(numbers)}d", *numbers)
        kept_key, kept_lists = self._kept
        if key != kept_key:
            lists = compute(*arguments)
            self._kept = (key, tuple(tuple(values) for values in lists))
            return lists
        return tuple([*values] for values in kept_lists)
