"""Input files by name or path (:mod:`smqtool.io.locate`, re-exported here) and output files (YAML, copies).

What task and scenario files contain is checked by the layers that use them
(:mod:`smqtool.trajectory.tasks.reader`, :mod:`smqtool.simulation.scenario.reader`)
from the mapping :func:`~smqtool.io.loader.load_yaml` returns.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import yaml

from smqtool._atomic import atomic_path
from smqtool.errors import DesignError
from smqtool.io.locate import (
    bundled_names,
    is_file,
    local_folder,
    resolve_named_file,
    scenarios_dir,
    tasks_dir,
)

__all__ = [
    "bundled_names",
    "copy_file_atomic",
    "dump_yaml",
    "is_file",
    "local_folder",
    "resolve_named_file",
    "scenarios_dir",
    "tasks_dir",
]


def dump_yaml(doc: dict[str, Any], header: str = "") -> str:
    """YAML text of a plain document (keys in insertion order), ``header`` lines first as ``# `` comments."""
    lines = "".join(f"# {ln}\n" for ln in header.splitlines()) if header else ""
    return lines + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)


def copy_file_atomic(source: Path, target: Path) -> Path:
    """Copy ``source`` to ``target`` atomically (nothing is written when ``target`` is ``source``); returns ``target``.

    Raises
    ------
    DesignError
        ``source`` cannot be read.
    """
    if target.resolve() == source.resolve():
        return target
    try:
        with atomic_path(target) as tmp:
            shutil.copyfile(source, tmp)
    except OSError as exc:
        raise DesignError(str(source), "", f"cannot copy to {target} ({exc.__class__.__name__}: {exc})") from None
    return target
