"""Strict reading of parsed YAML nodes into typed values, with dotted field paths.

Every check raises :class:`~smqtool.errors.DesignError` (or the error class the
reader was given) naming the file, the field path and the problem, e.g.
``designs/x.yaml: quadrotors[2].mass: must be > 0, got -0.6``.

Bounds: every number must be finite and within [-MAX_MAGNITUDE, MAX_MAGNITUDE]
(a physical range no design, task or scenario comes near; fields with tighter
ranges state them; durations and path radii/sides have floors MIN_DURATION and
MIN_LENGTH so that the derivatives built from them stay finite), lists hold at most MAX_ITEMS items, strings at most
MAX_STRING characters without control characters (names: none at all, other
text: newlines and tabs allowed). Keys and values echoed in messages have their
control characters escaped.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import DesignError

FloatArray = NDArray[np.float64]

__all__ = ["MAX_ITEMS", "MAX_MAGNITUDE", "MAX_STRING", "MIN_DURATION", "MIN_LENGTH", "Reader", "join", "printable"]

#: Largest |number| accepted anywhere [SI units].
MAX_MAGNITUDE = 1.0e6
#: Shortest duration accepted for a timed segment, ramp or task [s] (keeps 1/T**3 finite).
MIN_DURATION = 1.0e-3
#: Smallest radius or side length accepted for a path [m] (keeps 1/r**2 finite).
MIN_LENGTH = 1.0e-6
#: Largest number of items in a list (quadrotors, waypoints, events, ...).
MAX_ITEMS = 10_000
#: Longest string accepted [characters].
MAX_STRING = 10_000


def printable(text: str) -> str:
    """``text`` with control characters escaped (``\\x1b``, ``\\n``, ...), safe to echo on a terminal."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def join(path: str, key: str | int) -> str:
    """Dotted path of a child: ``join('a', 'b') == 'a.b'``, ``join('a', 2) == 'a[2]'`` (control characters escaped)."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    key = printable(key)
    return f"{path}.{key}" if path else key


class Reader:
    """Typed, strict accessors for one parsed file.

    Parameters
    ----------
    source : str
        File name used in error messages.
    error : type of DesignError
        Error class raised (DesignError or a subclass such as TaskError).
    """

    def __init__(self, source: str, error: type[DesignError] = DesignError) -> None:
        self.source = source
        self.error = error

    def fail(self, path: str, problem: str) -> DesignError:
        """Build (not raise) the error for ``path``."""
        return self.error(self.source, path, problem)

    # ---- containers -------------------------------------------------------------------
    def mapping(
        self, node: Any, path: str, required: tuple[str, ...], optional: tuple[str, ...] = ()
    ) -> Mapping[str, Any]:
        """Check ``node`` is a mapping with exactly the allowed keys."""
        if not isinstance(node, Mapping):
            raise self.fail(path or "(top level)", f"must be a mapping, got {_kind(node)}")
        allowed = set(required) | set(optional)
        for key in node:
            if not isinstance(key, str):
                raise self.fail(path or "(top level)", f"keys must be strings, got {printable(repr(key))[:60]}")
            if key not in allowed:
                hint = ", ".join(sorted(allowed))
                raise self.fail(join(path, key), f"unknown key (allowed: {hint})")
        for key in required:
            if key not in node:
                raise self.fail(join(path, key), "required key is missing")
        return node

    def sequence(self, node: Any, path: str, min_len: int = 0, max_len: int = MAX_ITEMS) -> list[Any]:
        """Check ``node`` is a list with ``min_len`` to ``max_len`` items."""
        if not isinstance(node, list):
            raise self.fail(path, f"must be a list, got {_kind(node)}")
        if len(node) < min_len:
            raise self.fail(path, f"needs at least {min_len} item(s), got {len(node)}")
        if len(node) > max_len:
            raise self.fail(path, f"has {len(node)} items, at most {max_len} allowed")
        return node

    # ---- scalars ----------------------------------------------------------------------
    def string(self, node: Any, path: str) -> str:
        """A string of at most MAX_STRING characters; newlines and tabs are its only control characters."""
        if not isinstance(node, str):
            raise self.fail(path, f"must be a string, got {_kind(node)}")
        if len(node) > MAX_STRING:
            raise self.fail(path, f"is {len(node)} characters long, at most {MAX_STRING} allowed")
        if not node.replace("\n", " ").replace("\t", " ").isprintable():
            raise self.fail(path, f"must not contain control characters, got {_kind(node)}")
        return node

    def name(self, node: Any, path: str) -> str:
        """A name: a non-empty string of at most 200 printable characters (no control characters, no newline)."""
        s = self.string(node, path)
        if not s or len(s) > 200 or not s.isprintable():
            raise self.fail(path, f"must be 1 to 200 printable characters on one line, got {_kind(node)}")
        return s

    def number(
        self,
        node: Any,
        path: str,
        *,
        gt: float | None = None,
        ge: float | None = None,
        lt: float | None = None,
        le: float | None = None,
    ) -> float:
        """A finite real number in [-MAX_MAGNITUDE, MAX_MAGNITUDE] with optional tighter bounds."""
        if isinstance(node, bool) or not isinstance(node, (int, float)):
            raise self.fail(path, f"must be a number, got {_kind(node)}")
        try:
            x = float(node)
        except OverflowError:
            bound = f"[-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}]"
            raise self.fail(path, f"must be within {bound}, got an integer too large for a float") from None
        if not math.isfinite(x):
            raise self.fail(path, f"must be finite, got {node}")
        if abs(x) > MAX_MAGNITUDE:
            raise self.fail(path, f"must be within [-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}], got {x:g}")
        if gt is not None and not x > gt:
            raise self.fail(path, f"must be > {gt:g}, got {x:g}")
        if ge is not None and not x >= ge:
            raise self.fail(path, f"must be >= {ge:g}, got {x:g}")
        if lt is not None and not x < lt:
            raise self.fail(path, f"must be < {lt:g}, got {x:g}")
        if le is not None and not x <= le:
            raise self.fail(path, f"must be <= {le:g}, got {x:g}")
        return x

    def vector(self, node: Any, path: str, size: int = 3) -> FloatArray:
        """A list of ``size`` finite numbers."""
        if not isinstance(node, list) or len(node) != size:
            got = f"a list of {len(node)}" if isinstance(node, list) else _kind(node)
            raise self.fail(path, f"must be a list of {size} numbers, got {got}")
        return np.array([self.number(v, join(path, k)) for k, v in enumerate(node)])

    def unit_vector(self, node: Any, path: str) -> FloatArray:
        """A non-zero 3-vector, returned normalised."""
        v = self.vector(node, path)
        nv = float(np.linalg.norm(v))
        if nv < 1e-9:
            raise self.fail(path, "must be a non-zero vector (zero length)")
        return v / nv

    def inertia(self, node: Any, path: str) -> FloatArray:
        """Inertia as 3 diagonal values or a 3x3 matrix; symmetric positive definite."""
        if isinstance(node, list) and len(node) == 3 and all(isinstance(r, list) for r in node):
            rows = [self.vector(r, join(path, k)) for k, r in enumerate(node)]
            J = np.array(rows)
            if not np.allclose(J, J.T, rtol=1e-9, atol=1e-12):
                raise self.fail(path, "3x3 inertia must be symmetric")
        elif isinstance(node, list) and len(node) == 3:
            J = np.diag(self.vector(node, path))
        else:
            raise self.fail(path, "must be 3 diagonal values or a 3x3 matrix [kg m^2]")
        eig = np.linalg.eigvalsh(J)
        if eig[0] <= 0.0:
            raise self.fail(path, f"must be positive definite (smallest eigenvalue {eig[0]:g})")
        return J


def _kind(node: Any) -> str:
    if node is None:
        return "nothing (null)"
    if isinstance(node, bool):
        return f"a boolean ({node})"
    if isinstance(node, Mapping):
        return "a mapping"
    if isinstance(node, list):
        return "a list"
    if isinstance(node, str):
        shown = node if len(node) <= 40 else node[:37] + "..."
        return f"the string {printable(repr(shown))}"
    return type(node).__name__
