"""The standing tick's kept read (`gaitdata.controller.kept`): the bits of the read it spares, in fresh lists."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.controller import GaitController
from gaitdata.controller.kept import KeptRead


def _bits(values) -> list:
    """Every float of nested lists or tuples as its hex form (so that -0.0 and 0.0 differ)."""
    out = []
    for value in values:
        out.extend(_bits(value) if isinstance(value, (list, tuple)) else [float(value).hex()])
    return out


def _reads(table):
    """(kept read, the reader's own computation): ``motion_rates`` or ``motion`` at (v, phase, rates)."""
    reader = table.reader()
    if hasattr(reader, "motion_rates"):
        return reader.motion_rates, lambda v, p, *rates: reader._read(v, p, tuple(rates))
    return (lambda v, p, *rates: reader.motion(v, p)), (lambda v, p, *rates: reader._motion(v, p))


@pytest.mark.parametrize("kind", ["lookup", "compact"])
def test_a_kept_read_is_the_computed_one_bit_for_bit_in_fresh_lists(lookup_adult, compact_adult, kind):
    """At speed 0 (and -0.0, rates of either zero, moving rates): again and again the computed bits, whatever the
    caller did to the lists it was given; each argument's own, as the cases alternate.
    """
    kept, computed = _reads(lookup_adult if kind == "lookup" else compact_adult)
    cases = [(0.0, 0.3, 0.0, 0.0, 0.0, 0.0), (0.0, 0.3, -0.0, 0.0, 0.0, -0.0), (-0.0, 0.3, 0.0, 0.0, 0.0, 0.0),
             (0.0, 0.7, 0.0, 0.0, 0.0, 0.0), (0.0, 0.3, 1.5, -2.0, 3.0, 0.5)]
    for case in cases + cases[::-1]:
        expected = _bits(computed(*case))
        for _ in range(3):
            lists = kept(*case)
            assert _bits(lists) == expected, case
            for values in lists:          # the controller changes its lists in place: the next read must not see it
                values[0] = 1e9


@pytest.mark.parametrize("kind", ["lookup", "compact"])
def test_a_controller_gives_the_same_bits_with_the_standing_read_kept_or_computed(lookup_adult, compact_adult,
                                                                                   monkeypatch, kind):
    """Standstill noise, a start, a stop and standing again, limits on: every field of every tick as without keeping."""
    table = lookup_adult if kind == "lookup" else compact_adult
    rng = np.random.default_rng(8)
    t = np.arange(1, 1501) * 0.001
    speeds = np.concatenate([rng.normal(0.0, 0.05, 500), np.minimum(np.minimum(1.5 * t, 1.2),
                                                                       np.maximum(0.0, 1.2 - 4.0 * (t - 1.1))),
                             np.zeros(700)])
    runs = []
    for keep in (True, False):
        if not keep:
            monkeypatch.setattr(KeptRead, "read", lambda self, numbers, compute, *arguments: compute(*arguments))
        controller = GaitController(table=table, max_velocity_dps=400.0, max_accel_dps2=8000.0)
        ticks = [controller.update(0.001, speed_mps=v) for v in speeds.tolist()]
        runs.append(_bits(ticks))
        assert ticks[0].standing and ticks[-1].standing and not all(tick.standing for tick in ticks)
    assert runs[0] == runs[1]
