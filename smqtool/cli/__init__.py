"""Command-line interface (``smqtool``): thin typer commands over the library.

Each command lives in its own module of this package and registers itself on
the shared :data:`app`; see :mod:`smqtool.cli._common` for the error boundary.
"""

from __future__ import annotations

from smqtool.cli import (
    allocate,  # noqa: F401  (registers the command)
    certify,  # noqa: F401  (registers certify-trajectory)
    check_design,  # noqa: F401  (registers the command)
    feasible_set,  # noqa: F401  (registers the feasible-set group)
    run,  # noqa: F401  (registers run: check, certify, simulate)
    simulate,  # noqa: F401  (registers simulate)
)
from smqtool.cli._common import app

__all__ = ["app", "main"]


def main() -> None:
    """Console-script entry point (``smqtool``)."""
    app()
