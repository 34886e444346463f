"""Progress bars on a terminal's stderr (transient: nothing is left once the work is done; none in a pipe or log).

:func:`fraction_bar` shows one bar of a fraction done (``simulate``, ``run``); :func:`block_bars` one bar per
block of solves (``feasible-set``'s SOCP support functions); :func:`backend_bar` opens the Dask backend with a bar of
the tasks done on it (campaigns, ``design sweep``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from smqtool.report.console.streams import err_console

if TYPE_CHECKING:
    from smqtool.parallel import Backend

__all__ = ["backend_bar", "block_bars", "fraction_bar"]


@contextmanager
def fraction_bar(label: str, quiet: bool = False) -> Iterator[Callable[[float], None]]:
    """A bar ``<label> ... 42% 0:00:03``; yields the callback that takes the fraction done, in [0, 1].

    Parameters
    ----------
    label : str
        What is being done, e.g. ``"simulating"``.
    quiet : bool
        No bar (``--json``); there is none either when stderr is not a terminal.
    """
    with Progress(
        TextColumn(label), BarColumn(), TextColumn("{task.percentage:>3.0f}%"), TimeElapsedColumn(),
        console=err_console, transient=True, disable=quiet or not err_console.is_terminal,
    ) as prog:  # fmt: skip
        bar = prog.add_task(label, total=1.0)
        yield lambda f: prog.update(bar, completed=f)


@contextmanager
def block_bars(active: bool, total: int, label: str) -> Iterator[Callable[[str, int], None] | None]:
    """One bar per block (``<label>, <block> set  12/500``), each of ``total`` steps; yields the callback taking
    (block, steps done), or None when not ``active``.

    Parameters
    ----------
    active : bool
        Whether there is slow work to show (else no bar and no callback).
    total : int
        Steps of each block.
    label : str
        What each step is, e.g. ``"SOCP support"``.
    """
    if not active:
        yield None
        return
    with Progress(
        TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        console=err_console, transient=True,
        disable=not err_console.is_terminal,  # a non-terminal would get a stray empty line
    ) as bar:  # fmt: skip
        tasks: dict[str, Any] = {}

        def update(block: str, done: int) -> None:
            if block not in tasks:
                tasks[block] = bar.add_task(f"{label}, {block} set", total=total)
            bar.update(tasks[block], completed=min(done, total))

        yield update


@contextmanager
def backend_bar(
    workers: int | None, scheduler: str | None, what: str, total: int | None, quiet: bool = False
) -> Iterator[tuple[Backend, Callable[[int, int], None]]]:
    """The Dask backend (:func:`smqtool.parallel.open_backend`) and a bar ``<what> (<backend>)  12/500  ETA``.

    Parameters
    ----------
    workers, scheduler
        As :func:`~smqtool.parallel.open_backend`: worker processes (0: serial, None: decided by the work), or the
        address of an existing scheduler.
    what : str
        What each task is, e.g. ``"runs"``, ``"candidates"``.
    total : int or None
        Tasks to do, when known before the backend starts (the library's callback gives it too).
    quiet : bool
        No bar (``--json``, or stderr not a terminal).

    Yields
    ------
    backend : Backend
        The open backend (closed on exit, also on Ctrl-C).
    progress : callable
        ``progress(done, total)``, the library's progress callback.
    """
    from smqtool.parallel import open_backend

    columns = (TextColumn("{task.description}"), BarColumn(bar_width=20), MofNCompleteColumn(),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())  # fmt: skip
    with open_backend(workers, scheduler) as backend, Progress(*columns, console=err_console, disable=quiet) as bar:
        task = bar.add_task(f"{what} ({backend.label})", total=total)

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total, description=f"{what} ({backend.label})")

        yield backend, progress
