"""SIGTERM and SIGHUP end a command like Ctrl-C, also when they arrive inside an asyncio task or callback.

(That a command answers them with 143 / 129 and one line: tests/runtime/cli/test_hostile_inputs.py.)
"""

from __future__ import annotations

import asyncio
import signal
import time

import pytest

from gaitdata import cli


@pytest.fixture
def ending_handlers():
    """The command line's SIGTERM/SIGHUP handlers, installed as `main` installs them, put back afterwards."""
    previous = cli._install_signal_handlers()
    yield
    for number, handler in previous.items():
        signal.signal(number, handler)


async def _signal_in_a_task_then_wait(signum: int, *, in_callback: bool) -> float:
    """Raise ``signum`` inside a background task's step (or a loop callback) while the main coroutine waits 2 s."""
    loop = asyncio.get_running_loop()
    if in_callback:
        loop.call_soon(signal.raise_signal, signum)
    else:
        async def background():
            signal.raise_signal(signum)   # the handler runs here, inside this task's step
            await asyncio.sleep(10)
        loop.create_task(background())
    started = time.monotonic()
    await asyncio.sleep(2.0)
    return time.monotonic() - started


@pytest.mark.parametrize("in_callback", [False, True], ids=["task", "callback"])
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP], ids=["SIGTERM", "SIGHUP"])
def test_an_ending_signal_inside_the_event_loop_ends_the_run(ending_handlers, signum, in_callback):
    """The signal must leave the event loop (nbclient runs ``reproduce``'s notebooks in asyncio), not stay in a task."""
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt) as raised:
        asyncio.run(_signal_in_a_task_then_wait(signum, in_callback=in_callback))
    assert raised.value.signum == signum and time.monotonic() - started < 1.5

