"""One registry of the figures smqtool reports, and one grammar for thresholds on them.

Every command and the studio name a figure by the same dotted key (a key of the ``check-design
--json`` document, nested keys joined by dots, list items by their index). :data:`FIGURES` gives
each capability figure once: its key, table label, unit and which direction is better. It serves
``check-design``'s table and reference figures, ``compare``'s rows, the studio's default metrics
and ``--require``. Below every layer (like :mod:`smqtool.errors`): plain data and parsing, no
numerics.

Thresholds (``--require`` and the sweep files' ``constraints``) share :func:`parse_threshold`:
``FIGURE<op>VALUE`` with ``op`` one of ``>= <= == != > <`` and VALUE a finite number or
``true``/``false`` (a yes/no figure counts as 1 or 0); a bare ``FIGURE`` or ``not FIGURE`` means
``FIGURE==true`` / ``FIGURE==false``. Documents are flattened by :func:`flatten` (one flattener).
"""

from __future__ import annotations

import math
import operator
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

__all__ = [
    "FIGURES",
    "OPERATORS",
    "REQUIREMENTS",
    "Figure",
    "Threshold",
    "better",
    "figure",
    "flatten",
    "labels",
    "parse_threshold",
]

#: Named requirements of ``check-design --require`` and the sweep files' ``require``.
REQUIREMENTS = ("full-actuation", "hover")


@dataclass(frozen=True)
class Figure:
    """One reported figure: dotted key, table label, unit and the better direction (``larger``/``smaller``)."""

    key: str
    label: str
    unit: str
    better: str


#: The capability figures of ``check-design`` (level hover; definitions in docs/check-design.md).
FIGURES: tuple[Figure, ...] = (
    Figure("mass_kg", "total mass [kg]", "kg", "smaller"),
    Figure("max_payload_kg", "max payload at CoM [kg]", "kg", "larger"),
    Figure("max_lateral_force_N.north", "max lateral force, North [N]", "N", "larger"),
    Figure("max_lateral_force_N.east", "max lateral force, East [N]", "N", "larger"),
    Figure("max_lateral_force_N.min_over_directions", "max lateral force, min over directions [N]", "N", "larger"),
    Figure("max_horizontal_force_N", "max horizontal force, any vertical force [N]", "N", "larger"),
    Figure("max_torque_Nm.roll", "max pure torque, roll (N axis) [N m]", "N m", "larger"),
    Figure("max_torque_Nm.pitch", "max pure torque, pitch (E axis) [N m]", "N m", "larger"),
    Figure("max_torque_Nm.yaw", "max pure torque, yaw (D axis) [N m]", "N m", "larger"),
    Figure("hover_margin", "hover margin (converged minimum) [N]", "N", "larger"),
    Figure("hover_margin_lower_bound", "hover margin, certified lower bound [N]", "N", "larger"),
    Figure("rank", "rank B(d)", "", "larger"),
    Figure("condition_number", "condition number of B(d)", "", "smaller"),
)
_BY_KEY = {f.key: f for f in FIGURES}


def figure(key: str) -> Figure:
    """The registry entry of ``key`` (KeyError when it is not a registered figure)."""
    return _BY_KEY[key]


def labels() -> dict[str, str]:
    """``{key: label}`` of every registered figure."""
    return {f.key: f.label for f in FIGURES}


def better(key: str) -> str:
    """``larger`` or ``smaller``: which direction of ``key`` wins."""
    return _BY_KEY[key].better


#: Comparison operators, longest first (so that ``>=`` is not read as ``>``).
OPERATORS: dict[str, Callable[[float, float], bool]] = {
    ">=": operator.ge,
    "<=": operator.le,
    "==": operator.eq,
    "!=": operator.ne,
    ">": operator.gt,
    "<": operator.lt,
}
_NAME = r"[A-Za-z_][A-Za-z0-9_.\-\[\]]*"
_CMP = re.compile(rf"^\s*({_NAME})\s*(>=|<=|==|!=|>|<)\s*([^\s<>=!]+)\s*$")
_BARE = re.compile(rf"^\s*(not\s+)?({_NAME})\s*$")
_BOOLEANS = {"true": 1.0, "false": 0.0}


@dataclass(frozen=True)
class Threshold:
    """A parsed threshold: ``figure op value`` (value in the figure's unit; 1/0 for yes/no)."""

    figure: str
    op: str
    value: float

    def met(self, x: float) -> bool:
        """Whether the figure's value ``x`` meets the threshold."""
        return OPERATORS[self.op](x, self.value)

    def __str__(self) -> str:
        return f"{self.figure}{self.op}{self.value:g}"


def parse_threshold(expr: str, bare: bool = False) -> Threshold | str:
    """Parse ``FIGURE<op>VALUE`` (and, with ``bare``, ``FIGURE`` / ``not FIGURE``); a str says what is wrong."""
    m = _CMP.match(expr)
    if m is None:
        b = _BARE.match(expr) if bare else None
        if b is None:
            return f"{expr!r} is not FIGURE<op>VALUE with op one of {', '.join(OPERATORS)} (e.g. 'max_payload_kg>=1.5')"
        return Threshold(b.group(2), "==", 0.0 if b.group(1) else 1.0)
    name, op, text = m.groups()
    if text.lower() in _BOOLEANS:
        return Threshold(name, op, _BOOLEANS[text.lower()])
    try:
        value = float(text)
    except ValueError:
        return f"{expr!r}: the threshold {text!r} is not a number"
    if not math.isfinite(value):
        return f"{expr!r}: the threshold must be a finite number"
    return Threshold(name, op, value)


def flatten(doc: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Leaves of a JSON document by dotted key (mappings and lists opened, list items by index)."""
    out: dict[str, Any] = {}
    for key, value in doc.items():
        _flatten(value, f"{prefix}{key}", out)
    return out


def _flatten(value: Any, key: str, out: dict[str, Any]) -> None:
    if isinstance(value, Mapping):
        for k, v in value.items():
            _flatten(v, f"{key}.{k}", out)
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            _flatten(v, f"{key}.{i}", out)
    else:
        out[key] = value
