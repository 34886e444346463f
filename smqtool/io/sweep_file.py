"""Finding and parsing a design-sweep file (``smqtool design sweep|optimize``): path or name -> strict YAML.

What the file contains is checked, and the typed
:class:`~smqtool.studio.spec.SweepSpec` built, by the studio's reader
(:mod:`smqtool.studio.sweep_file`), as task and scenario files are read by
their layers from the mapping :func:`~smqtool.io.loader.load_yaml` returns.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from smqtool.errors import DesignError
from smqtool.io.loader import load_yaml
from smqtool.io.locate import resolve_named_file, sweeps_dir

__all__ = ["load_sweep", "resolve_sweep_path"]


def resolve_sweep_path(path: str | Path) -> Path:
    """A sweep file given by path, or by name: ``./designs/sweeps/<name>.yaml`` first, then the bundled one.

    Raises
    ------
    DesignError
        Neither a file nor a known name (the message lists the bundled sweeps), or a file that cannot be accessed.
    """
    return resolve_named_file(path, sweeps_dir(), "sweep", DesignError)


def load_sweep(path: str | Path) -> Any:
    """The parsed YAML document of a sweep file (strict: duplicate keys rejected), not yet checked.

    Parameters
    ----------
    path : str or Path
        A sweep file, or the name of one (:func:`resolve_sweep_path`).

    Raises
    ------
    DesignError
        No such file or name, or unreadable or malformed YAML (file, line and column).
    """
    return load_yaml(resolve_sweep_path(path))
