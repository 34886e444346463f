"""The rich consoles of the command line (stdout and stderr) and what prints on them: escaped lines, JSON, inputs.

Every error and message is one line (:func:`one_line`); text from the user (file names, fields) is printed
without markup (:func:`safe`). JSON goes through :func:`smqtool.report.serialize.dumps` (never NaN or Infinity).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Mapping
from typing import Any

from rich.console import Console, ConsoleDimensions
from rich.markup import escape

from smqtool.report.serialize import dumps

__all__ = ["PIPE_WIDTH", "console", "err_console", "one_line", "print_inputs", "print_json", "safe"]

#: Width of output that is not a terminal (a pipe, a log file): wide enough that nothing is cut.
PIPE_WIDTH = 1000


def one_line(text: str) -> str:
    """``text`` with every non-printable character (newline, tab, ESC, ...) escaped, so it stays one line."""
    return "".join(ch if ch.isprintable() or ch == " " else ch.encode("unicode_escape").decode("ascii") for ch in text)


def safe(text: str) -> str:
    """``text`` for a rich console: one line (:func:`one_line`) and no markup (``[bold]`` printed as is)."""
    return escape(one_line(text))


class _Console(Console):
    """A rich console that reports a closed pipe as :class:`BrokenPipeError` (rich alone exits 1), and is
    :data:`PIPE_WIDTH` wide when its stream is not a terminal (rich would cut tables at the terminal's or 80
    columns in a log); ``COLUMNS`` still rules when set."""

    def on_broken_pipe(self) -> None:
        self.quiet = True
        raise BrokenPipeError

    @property
    def size(self) -> ConsoleDimensions:
        dims = super().size
        if self._width is None and "COLUMNS" not in os.environ and not self.is_terminal:
            return ConsoleDimensions(PIPE_WIDTH, dims.height)
        return dims

    @size.setter
    def size(self, new_size: tuple[int, int]) -> None:
        Console.size.fset(self, new_size)  # type: ignore[attr-defined]


console = _Console()
err_console = _Console(stderr=True)


def print_inputs(files: Mapping[str, object] | Iterable[tuple[str, object]]) -> None:
    """Say which file each input came from, one ``<role> file: <path>`` line each (human output, not ``--json``).

    Parameters
    ----------
    files : Mapping or iterable of (str, path) pairs
        Role (``design``, ``task``, ``scenario``, ``gains``, ``sweep`` ...) -> the file used (a name given on the
        command line resolves to ``./designs/...`` or the bundled copy, :mod:`smqtool.io.locate`).
    """
    for role, path in files.items() if isinstance(files, Mapping) else files:
        console.print(f"{safe(role)} file: {safe(str(path))}", highlight=False, soft_wrap=True)


def print_json(data: Any) -> None:
    """Write ``data`` as indented JSON to stdout (keys in insertion order; never NaN or Infinity)."""
    sys.stdout.write(dumps(data) + "\n")
