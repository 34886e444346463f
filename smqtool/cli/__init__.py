"""Command-line interface (``smqtool``): thin typer commands over the library.

Each command lives in its own module of this package and registers itself on
the shared :data:`app`; see :mod:`smqtool.cli._common` for the error boundary.
"""

from __future__ import annotations

import os
import sys

from smqtool.cli import (
    allocate,  # noqa: F401  (registers the command)
    certify,  # noqa: F401  (registers certify-trajectory)
    check_design,  # noqa: F401  (registers the command)
    compare,  # noqa: F401  (registers the command)
    design_cmd,  # noqa: F401  (registers the design group: sweep, optimize)
    export,  # noqa: F401  (registers the export group)
    feasible_set,  # noqa: F401  (registers the feasible-set group)
    run,  # noqa: F401  (registers run: check, certify, simulate)
    simulate,  # noqa: F401  (registers simulate)
)
from smqtool.cli._common import EXIT_INTERRUPTED, app

__all__ = ["app", "main"]


def main() -> None:
    """Console-script entry point (``smqtool``).

    After an interrupt (exit 130; the boundary already removed partial output and
    said so) the process ends at once, without the interpreter's finalisation: a
    native library that saw the SIGINT too could otherwise re-raise it there and the
    process would die by the signal instead of exiting 130.
    """
    try:
        app()
    except SystemExit as exc:
        if exc.code == EXIT_INTERRUPTED:
            for stream in (sys.stdout, sys.stderr):
                try:
                    stream.flush()
                except (OSError, ValueError):
                    pass
            os._exit(EXIT_INTERRUPTED)
        raise
