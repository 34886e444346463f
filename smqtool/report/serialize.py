"""The one home of JSON serialisation: a number formatter and a strict ``dumps``.

Every JSON document smqtool prints or writes goes through :func:`dumps`, which
refuses non-finite numbers (JSON has neither NaN nor Infinity). Documents are
built from plain values with :func:`num` (a float that may legitimately be
infinite or undefined) and :func:`jsonable` (numpy scalars and arrays).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from smqtool.errors import SolverError

__all__ = ["num", "jsonable", "nonfinite_as_json", "dumps"]


def num(x: float | None) -> float | str | None:
    """JSON-safe number: ``inf``/``-inf`` -> ``"inf"``/``"-inf"``, NaN or None -> None.

    Parameters
    ----------
    x : float or None
        A figure that may be unbounded (``inf``: e.g. no finite time scale) or undefined (NaN).

    Returns
    -------
    float, str or None
    """
    if x is None:
        return None
    x = float(x)
    if math.isnan(x):
        return None
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays (recursively, inside mappings and sequences) to plain Python values."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    return obj


def nonfinite_as_json(obj: Any) -> Any:
    """:func:`jsonable`, then every float through :func:`num` (NaN -> None, inf -> ``"inf"``), recursively.

    For documents whose figures may legitimately be undefined (the metrics of a run
    that diverged); everywhere else a non-finite number is a bug that :func:`dumps` refuses.
    """
    obj = jsonable(obj)
    if isinstance(obj, dict):
        return {k: nonfinite_as_json(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [nonfinite_as_json(v) for v in obj]
    if isinstance(obj, float):
        return num(obj)
    return obj


def dumps(data: Any, indent: int | None = 2) -> str:
    """Serialise ``data`` to JSON text (keys in insertion order), refusing NaN and Infinity.

    Parameters
    ----------
    data : Any
        Plain values (numpy values are converted by :func:`jsonable`).
    indent : int or None

    Returns
    -------
    str

    Raises
    ------
    SolverError
        A non-finite number reached the document: a bug upstream, never printed as ``NaN``.
    """
    try:
        return json.dumps(jsonable(data), indent=indent, allow_nan=False)
    except ValueError as exc:
        raise SolverError(f"internal: a non-finite number reached a JSON document ({exc})") from None
