"""Write design documents (plain mappings in the design-file schema) as YAML that ``check-design`` loads as is.

The document is validated with :func:`smqtool.io.loader.parse_design`
before it is written, so a written file always loads; numbers are written as
plain floats with full precision (``repr``), so the loaded platform is the one
that was analysed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml

from smqtool._atomic import write_text_atomic
from smqtool.io.loader import parse_design

__all__ = ["dump_design", "write_design"]


def _plain(node: Any) -> Any:
    """Nested lists / dicts of built-in scalars (numpy scalars and arrays converted)."""
    if isinstance(node, dict):
        return {str(k): _plain(v) for k, v in node.items()}
    if isinstance(node, (list, tuple)):
        return [_plain(v) for v in node]
    if isinstance(node, np.ndarray):
        return _plain(node.tolist())
    if isinstance(node, (bool, np.bool_)):
        return bool(node)
    if isinstance(node, (int, np.integer)):
        return int(node)
    if isinstance(node, (float, np.floating)):
        return float(node)
    return node


class _Dumper(yaml.SafeDumper):
    """Short lists of numbers in flow style ([x, y, z]); everything else in block style."""


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    flow = all(isinstance(v, (int, float)) or isinstance(v, list) for v in data) and len(data) <= 9
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _represent_list)


def dump_design(doc: dict[str, Any], header: str = "") -> str:
    """The YAML text of a design document.

    Parameters
    ----------
    doc : dict
        A mapping in the design-file schema (``name``, ``frame``, ``quadrotors``, ...).
    header : str
        Comment lines put first (each prefixed with ``# ``).

    Raises
    ------
    DesignError
        When ``doc`` is not a valid design (nothing is written then).
    """
    plain = _plain(doc)
    parse_design(plain, f"design {plain.get('name', '?')!r} to be written")
    lines = "".join(f"# {ln}\n" if ln else "#\n" for ln in header.splitlines()) if header else ""
    return lines + yaml.dump(plain, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=120)


def write_design(path: str | Path, doc: dict[str, Any], header: str = "") -> Path:
    """Validate ``doc`` and write it atomically to ``path`` (see :func:`dump_design`); returns the path."""
    return write_text_atomic(path, dump_design(doc, header))
