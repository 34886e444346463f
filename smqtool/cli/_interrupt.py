"""Ctrl-C at the command line's error boundary: exit 130, one line, no partial output, no traceback.

The first SIGINT raises KeyboardInterrupt in the main thread, so that the command's
atomic writes clean up; the boundary (:mod:`smqtool.cli._common`) then exits 130 with
one line on stderr, whatever exception the interrupted code ends with. A second Ctrl-C
ends the process at once. A KeyboardInterrupt swallowed by a native callback (numba's
compiler calls back into Python while it generates machine code) is delivered again
from a short-lived thread; a Ctrl-C during the interpreter's teardown, after the output
is complete, keeps the command's own exit code. An interrupted console-script run ends
without the interpreter's teardown (:func:`exit_now`), and the exception it ended with
is kept alive until then (:func:`interrupted`).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from typing import Any, NoReturn

import typer

__all__ = ["EXIT_INTERRUPTED", "REDELIVER_S", "Interrupt", "exit_now", "interrupted", "kept_interrupted",
           "late_interrupt"]  # fmt: skip

EXIT_INTERRUPTED = 130

REDELIVER_S = 0.02  # [s] before a KeyboardInterrupt swallowed by a native callback is delivered again


class Interrupt:
    """Ctrl-C at the boundary: the first SIGINT raises KeyboardInterrupt (partial output is cleaned up).

    Whatever exception the interrupted code then ends with (a library may turn the
    KeyboardInterrupt into its own error while cleaning up), the run exits 130. A
    second Ctrl-C ends the process at once (exit 130), like most command-line tools.
    """

    hit = False
    reported = False
    pending = False  # a swallowed Ctrl-C is about to be delivered again (:meth:`unraisable`)
    redelivery: threading.Timer | None = None
    held: list[BaseException] = []  # see :func:`interrupted`

    @classmethod
    def handler(cls, signum: int, frame: object) -> None:
        if cls.hit:  # the second Ctrl-C
            interrupted()
            exit_now(EXIT_INTERRUPTED)
        cls.hit, cls.pending = True, False
        raise KeyboardInterrupt

    @classmethod
    def seen(cls) -> bool:
        """Whether Ctrl-C was pressed (delivered, or swallowed and about to be delivered again)."""
        return cls.hit or cls.pending

    @classmethod
    def unraisable(cls, info: Any) -> None:
        """A KeyboardInterrupt swallowed inside a native callback (numba's compiler): send SIGINT again from a
        thread once this hook has returned (raised in here it would only be "ignored"); print nothing.

        Until it arrives, :meth:`seen` stays true: the interrupted native code may fail first (numba then
        finds no machine code to cache and raises RuntimeError), and that error is the interruption too.
        """
        main = threading.main_thread().ident
        if info.exc_type is KeyboardInterrupt and cls.hit and main is not None:
            cls.hit, cls.pending = False, True
            cls.redelivery = threading.Timer(REDELIVER_S, signal.pthread_kill, (main, signal.SIGINT))
            cls.redelivery.daemon = True
            cls.redelivery.start()
            return
        sys.__unraisablehook__(info)

    @classmethod
    def install(cls) -> Any:
        """Install the handler (main thread only); returns the previous one, or None when not installed."""
        cls.hit = cls.reported = cls.pending = False
        cls.held.clear()
        if threading.current_thread() is not threading.main_thread():
            return None
        sys.unraisablehook = cls.unraisable
        return signal.signal(signal.SIGINT, cls.handler)


def interrupted(exc: BaseException | None = None) -> int:
    """Say (once) that the run was interrupted, and cancel a redelivery not sent yet; returns 130.

    ``exc``, the exception the interrupted code ended with, is kept (:attr:`Interrupt.held`) until the
    process ends: its traceback holds the frames of the interrupted code, and freeing them would run
    the destructors of what they hold. After a Ctrl-C inside numba's compiler those are llvmlite
    objects half built, whose destructors print "Exception ignored" tracebacks or crash.
    """
    if exc is not None:
        Interrupt.held.append(exc)
    Interrupt.hit, Interrupt.pending = True, False
    if Interrupt.redelivery is not None:
        Interrupt.redelivery.cancel()
    if Interrupt.reported:
        return EXIT_INTERRUPTED
    Interrupt.reported = True
    try:
        sys.stderr.write("interrupted: no partial output was kept\n")
        sys.stderr.flush()
    except (BrokenPipeError, ValueError):
        pass
    return EXIT_INTERRUPTED


def kept_interrupted(message: str) -> NoReturn:
    """Exit 130 with ``message`` (one line on stderr) instead of the boundary's "no partial output was kept".

    For a command whose finished rows are kept for a rerun to resume (``design sweep``, campaigns): the
    message says what is kept; the boundary then only sets the exit code.
    """
    Interrupt.hit = Interrupt.reported = True
    sys.stderr.write(message + "\n")
    raise typer.Exit(EXIT_INTERRUPTED)


def late_interrupt(code: int) -> None:
    """After the command finished (its output complete), a Ctrl-C during the interpreter's teardown ends the
    process at once with the command's own exit code, instead of killing it by the signal."""
    if threading.current_thread() is not threading.main_thread():
        return

    def handler(signum: int, frame: object) -> None:
        exit_now(code)

    signal.signal(signal.SIGINT, handler)


def exit_now(code: int) -> None:
    """Flush stdout and stderr and end the process with ``code``, without the interpreter's teardown.

    The console script (:func:`smqtool.cli.main`) ends this way after an interrupted run:
    a Ctrl-C inside numba's compiler can leave llvmlite's objects half built, and their
    destructors at teardown then print "Exception ignored" tracebacks or crash (seen:
    SIGSEGV). Everything the command must undo (temporary output, a Dask cluster) is
    undone before the boundary returns, by ``finally`` blocks and context managers, not
    at exit.
    """
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(code)
