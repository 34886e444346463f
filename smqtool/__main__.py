"""``python -m smqtool`` runs the command-line interface.

:func:`run` imports the CLI (numpy, numba, typer ...: a second or more) inside the
interrupt guard, so a Ctrl-C even during start-up is the one line and exit code
130 of every interrupted command (:mod:`smqtool.cli._common`), not a traceback.
"""

from __future__ import annotations

import os
import sys

EXIT_INTERRUPTED = 130


def run() -> None:
    """Import and run the CLI; a KeyboardInterrupt while importing exits 130 with one line.

    Before anything imports numba it chooses numba's LLVM level 1 (:func:`smqtool._jit.prefer_fast_compile`:
    the same kernel speed, a shorter first run), unless the user set ``NUMBA_OPT``.
    """
    try:
        from smqtool._jit import prefer_fast_compile

        prefer_fast_compile()
        from smqtool.cli import main

        main()
    except KeyboardInterrupt:  # before (or after) the CLI's own boundary was in place
        sys.stderr.write("interrupted: no partial output was kept\n")
        sys.stderr.flush()
        os._exit(EXIT_INTERRUPTED)  # no finalisation: it could re-raise the SIGINT (see smqtool.cli.main)


if __name__ == "__main__":
    run()
