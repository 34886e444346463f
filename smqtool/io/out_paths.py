"""Checks, before any work, that an output folder or file can be written (nothing is created).

Every command that writes calls one of these on its ``--out`` first, so that a read-only folder, a file
where a folder is wanted (or the reverse) or a parent that cannot be created is refused at once, naming
the option (:class:`~smqtool.errors.ArgumentError`, exit 2), instead of failing after the work.
"""

from __future__ import annotations

import os
from pathlib import Path

from smqtool.errors import ArgumentError

__all__ = ["FIG_SUFFIXES", "check_output_file", "check_output_folder", "figure_path"]

#: Static figures (matplotlib) and the interactive page (plotly, ``--format html``).
FIG_SUFFIXES = (".png", ".pdf", ".svg", ".html")


def _shown(path: Path) -> str:
    """``path`` on one line (control characters escaped), for a message."""
    text = str(path)
    return "".join(ch if ch.isprintable() or ch == " " else ch.encode("unicode_escape").decode("ascii") for ch in text)


def _creatable(path: Path, option: str, what: str) -> None:
    """Raise unless the missing ``path`` can be created: its nearest existing ancestor is a writable folder."""
    anc = path.absolute().parent
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise ArgumentError(option, f"cannot create {what} {_shown(path)}: {_shown(anc)} is not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise ArgumentError(option, f"cannot create {what} {_shown(path)}: {_shown(anc)} is not writable")


def check_output_folder(path: Path, option: str = "--out") -> None:
    """Check that ``path`` is (or can be created as) a writable folder; creates nothing.

    Parameters
    ----------
    path : Path
        The folder asked for.
    option : str
        The option named in the error.

    Raises
    ------
    ArgumentError
        ``path`` is a file, or a parent is, or the folder (or its nearest existing parent) is not writable.
    """
    if path.exists():
        if not path.is_dir():
            raise ArgumentError(option, f"{_shown(path)} exists and is not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise ArgumentError(option, f"folder {_shown(path)} is not writable")
        return
    _creatable(path, option, "folder")


def check_output_file(path: Path, option: str = "--out") -> None:
    """Check that the file ``path`` can be written (missing parents are created later); creates nothing.

    Parameters
    ----------
    path : Path
        The file asked for.
    option : str
        The option named in the error.

    Raises
    ------
    ArgumentError
        ``path`` is a folder, is not writable, or its parent cannot be created or written.
    """
    if path.is_dir():
        raise ArgumentError(option, f"{_shown(path)} is a folder, not a file")
    if path.exists():
        if not os.access(path, os.W_OK) or not os.access(path.parent, os.W_OK | os.X_OK):
            raise ArgumentError(option, f"{_shown(path)} is not writable")
        return
    if path.parent.exists() and path.parent.is_dir():
        if not os.access(path.parent, os.W_OK | os.X_OK):
            raise ArgumentError(option, f"folder {_shown(path.parent)} is not writable")
        return
    _creatable(path, option, "file")


def figure_path(out: Path, fig_format: str | None, name: str) -> Path:
    """The figure file of ``--out OUT [--format F]``, checked writable (nothing is created yet).

    Parameters
    ----------
    out : Path
        A folder (the figure is ``<name>.<F>`` in it), unless it ends in a figure suffix (:data:`FIG_SUFFIXES`)
        and is not an existing folder: then it is the figure file itself, in the format of its suffix.
    fig_format : str or None
        ``png``, ``pdf``, ``svg`` or ``html`` (the interactive page); None: the suffix's, else ``png``.
    name : str
        File name of the figure in a folder, without its suffix.

    Returns
    -------
    Path

    Raises
    ------
    ArgumentError
        ``--format`` contradicts the file name's suffix, or the output cannot be written.
    """
    if out.suffix.lower() in FIG_SUFFIXES and not out.is_dir():
        if fig_format is not None and out.suffix.lower() != "." + fig_format:
            raise ArgumentError("--format", f"{fig_format} contradicts the figure file name {_shown(out)}")
        check_output_file(out)
        return out
    check_output_folder(out)
    return out / f"{name}.{fig_format or 'png'}"
