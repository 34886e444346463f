"""Command-line interface (``smqtool``): thin typer commands over the library.

Each command lives in its own module of this package and registers itself on
the shared :data:`app` when imported; see :mod:`smqtool.cli._common` for the error
boundary. The modules are imported lazily, only the one of the command that runs
(:mod:`smqtool.cli._lazy`: ``smqtool --help`` lists every command from a table).
"""

from __future__ import annotations

import os

from smqtool._jit import install_compile_notice
from smqtool.cli._common import EXIT_INTERRUPTED, app
from smqtool.cli._interrupt import exit_now
from smqtool.cli._lazy import LazyGroup

app.info.cls = LazyGroup  # the root group loads a command's module when that command is used

__all__ = ["app", "main"]


def main() -> None:
    """Console-script entry point (``smqtool``).

    After an interrupt (exit 130; the boundary already removed partial output and
    said so) the process ends at once, without the interpreter's finalisation: a
    native library that saw the SIGINT too could otherwise re-raise it there and the
    process would die by the signal instead of exiting 130, and llvmlite objects left half
    built by a Ctrl-C inside numba's compiler could crash in their destructors
    (:func:`smqtool.cli._interrupt.exit_now`).

    A first run writes one line on stderr when numba starts compiling kernels, and on a
    terminal an elapsed-time line while it lasts (:func:`smqtool._jit.install_compile_notice`).
    ``SMQTOOL_COMPILE_NOTICE=0`` in the environment turns it off (scripts and test harnesses
    that need stderr to carry nothing but errors; the test suite sets it).
    """
    if os.environ.get("SMQTOOL_COMPILE_NOTICE", "1") != "0":
        install_compile_notice()
    try:
        app()
    except SystemExit as exc:
        if exc.code == EXIT_INTERRUPTED:
            exit_now(EXIT_INTERRUPTED)
        raise
