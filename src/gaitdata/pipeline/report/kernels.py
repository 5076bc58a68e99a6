"""Kernels for `gaitdata reproduce`: started ahead, executed by nbclient, stopped on any exit.

One kernel runs every notebook (``Kernel(shared=True)``): it takes the state a notebook starts from
after its warm-up imports, and is renewed to it before each further notebook
(`gaitdata.pipeline.report.kernel_state`), which saves a kernel's start and imports per notebook
(~3.5 CPU-s each). ``run_notebooks(kernel_per_notebook=True)`` starts one per notebook instead.

Signals. nbclient installs its own SIGINT and SIGTERM handlers while it executes a notebook;
they shut the kernel down, so that a Ctrl-C ends as "DeadKernelError" in the running cell, and
on the way out they reset SIGTERM to the default action (the next SIGTERM would kill the
process without cleaning up). `execute_notebook` uses a client without those handlers: the
interrupt reaches the caller as `KeyboardInterrupt` (or whatever the caller's SIGTERM handler
raises), pending asyncio tasks are cancelled, and the caller's ``finally`` stops the kernels.
The kernels run in their own session (jupyter_client's launcher), so a Ctrl-C at the terminal
does not reach them, and they exit when this process dies (ipykernel's parent poller).
"""

from __future__ import annotations

import re
import shutil
from collections.abc import Sequence
from contextlib import asynccontextmanager
from pathlib import Path

from ...errors import NotebookExecutionError

__all__ = ["KERNEL_NAME", "WARM_MODULES", "NOT_WARMED", "warm_modules_for", "Kernel", "execute_notebook",
           "cancel_pending_tasks"]

KERNEL_NAME = "python3"

#: Modules imported when a kernel starts, before any notebook cell runs (in a private namespace,
#: so the notebook's own namespace stays empty). The next notebook's kernel is started while
#: the current notebook runs, so these imports overlap with its execution.
WARM_MODULES: tuple[str, ...] = (
    "numpy", "pandas", "scipy.stats", "matplotlib.figure", "matplotlib.backends.backend_agg",
    "gaitdata", "gaitdata.pipeline.report.figures.style", "gaitdata.pipeline.report.tables",
    "gaitdata.pipeline.models.walking",
)

#: Warm-up modules a notebook does not import (checked by running its code): its kernel skips them,
#: since a module imported for nothing is CPU spent for nothing (``scipy.stats`` alone ~0.75 CPU-s).
NOT_WARMED: dict[str, tuple[str, ...]] = {
    "figures3_4_5_extrema_on_curves.ipynb": ("scipy.stats",),
    "table1_joint_rows.ipynb": ("scipy.stats",),
    "trajectories.ipynb": ("scipy.stats", "gaitdata.pipeline.report.tables"),
}


def warm_modules_for(notebook: str, warm_modules: Sequence[str] = WARM_MODULES) -> tuple[str, ...]:
    """The modules of ``warm_modules`` the kernel of ``notebook`` (a file name) imports at start-up.

    Every one, in order, but those `NOT_WARMED` lists for that notebook.
    """
    skipped = set(NOT_WARMED.get(Path(notebook).name, ()))
    return tuple(m for m in warm_modules if m not in skipped)


_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


class Kernel:
    """A fresh IPython kernel for one notebook, started ahead of use (IPC transport).

    Its sockets and connection file live in ``socket_dir`` (one directory per run, removed
    with the run), so nothing is left in Jupyter's runtime directory.
    """

    def __init__(self, *, env: dict, cwd: Path, socket_dir: Path, number: int,
                 kernel_name: str = KERNEL_NAME, warm_modules: Sequence[str] = WARM_MODULES,
                 shared: bool = False):
        from jupyter_client.manager import AsyncKernelManager
        from jupyter_core.utils import run_sync

        self._run_sync = run_sync
        self.km = AsyncKernelManager(kernel_name=kernel_name, transport="ipc",
                                     ip=str(Path(socket_dir) / f"k{number}"),
                                     connection_file=str(Path(socket_dir) / f"kernel-{number}.json"))
        self._env, self._cwd, self._warm = env, cwd, tuple(warm_modules)
        #: Runs notebook after notebook (`kernel_state.renew` before each but the first).
        self.shared = shared
        #: How many notebooks `execute_notebook` has begun in this kernel.
        self.notebooks_begun = 0

    def start(self) -> Kernel:
        """Start the kernel process (it imports the warm-up modules while the caller goes on).

        A shared kernel then takes the state each notebook starts from (`kernel_state.remember`).
        """
        code = ("import importlib\nfor m in %r:\n    try:\n        importlib.import_module(m)\n"
                "    except Exception:\n        pass\n" % (self._warm,))
        if self.shared:
            code += "importlib.import_module('gaitdata.pipeline.report.kernel_state').remember()\n"
        arguments = [f"--IPKernelApp.exec_lines=exec({code!r}, {{}})"] if self._warm or self.shared else []
        self._run_sync(self.km.start_kernel)(env=self._env, cwd=str(self._cwd), extra_arguments=arguments)
        return self

    def shutdown(self) -> None:
        """Stop the kernel (idempotent); also removes its connection file and sockets."""
        if self.km.has_kernel:
            self._run_sync(self.km.shutdown_kernel)(now=True)


def cancel_pending_tasks() -> None:
    """Cancel what an interrupted nbclient call left pending on this thread's event loop."""
    import asyncio

    from jupyter_core.utils import ensure_event_loop

    loop = ensure_event_loop()
    if loop.is_running() or loop.is_closed():
        return
    pending = [task for task in asyncio.all_tasks(loop) if not task.done()]
    for task in pending:
        task.cancel()
    if pending:
        loop.run_until_complete(asyncio.gather(*pending, return_exceptions=True))


def _client_class():
    from nbclient import NotebookClient

    class QuietClient(NotebookClient):
        """`NotebookClient` on a kernel it does not own, without nbclient's signal handlers.

        ``renew``: first run `kernel_state.RENEW_CODE` silently (a shared kernel's next notebook).
        """

        renew = False

        @asynccontextmanager
        async def async_setup_kernel(self, **kwargs):
            if self.kc is None:
                await self.async_start_new_kernel_client()
            if self.renew:
                await self._renew()
            yield

        async def _renew(self):
            from .kernel_state import RENEW_CODE

            msg_id = self.kc.execute(RENEW_CODE, silent=True, store_history=False)
            reply = await self.async_wait_for_reply(msg_id)
            content = reply["content"] if reply is not None else {}
            if content.get("status") != "ok":
                raise RuntimeError("the shared kernel could not be renewed for the next notebook: "
                                   f"{content.get('ename', 'no reply')}: {content.get('evalue', '')}")

    return QuietClient


def _first_line(source: str) -> str:
    for line in source.splitlines():
        if line.strip():
            return line.strip()
    return ""


def _execution_error(exc, nb, index, path: Path) -> NotebookExecutionError:
    first = _first_line(nb.cells[index].source) if index is not None else ""
    ename = getattr(exc, "ename", type(exc).__name__)
    evalue = getattr(exc, "evalue", str(exc).strip().splitlines()[-1] if str(exc).strip() else "")
    where = f"cell {index}" if index is not None else "kernel start"
    error = NotebookExecutionError(
        f"notebook {path.name} failed in {where} ({first!r}): {ename}: {evalue}",
        notebook=path.name, cell_index=index, first_line=first, ename=ename,
        evalue=str(evalue), traceback=_ANSI.sub("", str(exc)),
    )
    error.notebook_node = nb
    return error


def execute_notebook(path: Path, *, cwd: Path, env: dict, timeout: float, kernel: Kernel | None = None,
                     kernel_name: str = KERNEL_NAME):
    """Execute one notebook in a fresh kernel (or one renewed as fresh); return the executed `nbformat` node.

    ``kernel`` is a started `Kernel` to use (it is not shut down here); without one a kernel
    is started for this notebook and stopped after it. A shared kernel (``Kernel(shared=True)``)
    is renewed before every notebook but its first (`gaitdata.pipeline.report.kernel_state`).
    Raises `NotebookExecutionError` naming the cell on the first error; the partially executed
    notebook is attached to the exception as ``.notebook_node``. An interrupt (`KeyboardInterrupt`,
    or what a SIGTERM handler raises) propagates unchanged.
    """
    import nbformat
    from nbclient.exceptions import (
        CellExecutionError,
        CellTimeoutError,
        DeadKernelError,
    )

    from .build_directory import make_socket_dir

    own = None
    if kernel is None:
        own = make_socket_dir()
        kernel = Kernel(env=env, cwd=cwd, socket_dir=own, number=0, kernel_name=kernel_name, warm_modules=())
    nb = nbformat.read(path, as_version=4)
    current: dict = {"index": None}

    def on_cell_start(cell, cell_index, **_):
        current["index"] = cell_index

    client = _client_class()(
        nb, timeout=timeout, kernel_name=kernel_name, allow_errors=False, record_timing=False,
        resources={"metadata": {"path": str(cwd)}}, on_cell_start=on_cell_start, km=kernel.km,
    )
    client.renew = kernel.shared and kernel.notebooks_begun > 0
    kernel.notebooks_begun += 1
    try:
        if own is not None:
            kernel.start()
        client.execute()
    except (CellExecutionError, CellTimeoutError, DeadKernelError) as exc:
        raise _execution_error(exc, nb, current["index"], path) from None
    except BaseException:
        cancel_pending_tasks()
        raise
    finally:
        if client.kc is not None:
            client.kc.stop_channels()
        if own is not None:
            kernel.shutdown()
            shutil.rmtree(own, ignore_errors=True)
    return nb
