"""``--require "FIGURE<op>VALUE"``: thresholds on any numeric figure of a command's JSON document.

A requirement is ``name<op>value`` with ``op`` one of ``>=``, ``<=``, ``>``, ``<``, ``==``, ``!=``; ``value``
is a number, or ``true``/``false`` for a yes/no figure (``fault_tolerant==true``; a yes/no figure counts
as 1 or 0); ``name`` is a key of the document, nested keys joined by dots (``max_torque_Nm.yaw``) and list
items by their index (``peak_thrust_use.0``). The grammar and the flattener are the registry's
(:func:`smqtool.registry.parse_threshold`, :func:`smqtool.registry.flatten`). A malformed expression or
an unknown figure is bad input (:class:`~smqtool.errors.ArgumentError` naming ``--require``, exit 2); a
threshold that is not met is a failed verdict (exit 1), described as ``max_payload_kg = 1.299 (required >= 1.5)``.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from typing import Any

from smqtool.errors import ArgumentError
from smqtool.registry import REQUIREMENTS, Threshold, flatten, parse_threshold

__all__ = ["check_requirements", "is_threshold", "parse_requirement", "parse_requirements", "requirement_verdicts",
           "split_requirements"]  # fmt: skip


def is_threshold(expr: str) -> bool:
    """Whether ``expr`` is meant as a threshold (it contains a comparison operator), not a named requirement."""
    return any(ch in expr for ch in "<>=!")


def parse_requirement(expr: str, option: str = "--require") -> Threshold:
    """Parse ``name<op>value`` (:func:`smqtool.registry.parse_threshold`).

    Raises
    ------
    ArgumentError
        (named ``option``) the expression is not ``name<op>value`` with a finite number or true/false as value.
    """
    t = parse_threshold(expr)
    if isinstance(t, str):
        raise ArgumentError(option, t)
    return t


def parse_requirements(exprs: Sequence[str] | None, option: str = "--require") -> list[str]:
    """The ``--require`` expressions given (``[]`` for None), each checked by :func:`parse_requirement`.

    Call it before any work, so that a malformed threshold is refused at once (exit 2).
    """
    for expr in exprs or []:
        parse_requirement(expr, option)
    return list(exprs or [])


def split_requirements(given: Sequence[str] | None, option: str = "--require") -> tuple[list[str], list[str]]:
    """``(named, thresholds)`` of ``check-design --require``: names of :data:`~smqtool.registry.REQUIREMENTS`
    and ``FIGURE<op>VALUE`` thresholds, each refused (:class:`ArgumentError`) before any work when malformed."""
    named = [r for r in given or [] if not is_threshold(r)]
    for r in named:
        if r not in REQUIREMENTS:
            raise ArgumentError(
                option,
                f"unknown requirement {r!r} (one of: {', '.join(REQUIREMENTS)}, or FIGURE<op>VALUE such as "
                "'max_payload_kg>=1.5')",
            )
    return named, parse_requirements([r for r in given or [] if is_threshold(r)], option)


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _lookup(figures: Mapping[str, Any], t: Threshold, option: str) -> float | None:
    """The value of ``t.figure`` (None when the figure is known but has no value in this run)."""
    if t.figure not in figures:
        numeric = sorted(k for k, v in figures.items() if _number(v) or v is None)
        close = difflib.get_close_matches(t.figure, numeric, n=3, cutoff=0.6)
        hint = (
            f"did you mean {' or '.join(close)}?"
            if close
            else f"the figures are the numeric keys of --json: {', '.join(numeric[:8])}, ..."
        )
        raise ArgumentError(option, f"unknown figure {t.figure!r} ({hint})")
    v = figures[t.figure]
    if v is not None and not (_number(v) or isinstance(v, bool)):
        raise ArgumentError(option, f"figure {t.figure!r} is not a number or yes/no (it is {v!r})")
    return None if v is None else float(v)


def check_requirements(figures: Mapping[str, Any], exprs: Sequence[str], option: str = "--require") -> list[str]:
    """Check threshold expressions on a command's figures; returns the descriptions of those not met.

    Parameters
    ----------
    figures : Mapping
        The command's JSON document (nested; flattened here with :func:`smqtool.registry.flatten`) or an
        already flat mapping of dotted keys to values.
    exprs : sequence of str
        ``name<op>value`` expressions (:func:`parse_requirement`).
    option : str
        The option named in errors.

    Returns
    -------
    list of str
        One ``"figure = value (required op threshold)"`` per threshold not met, in the order given; a figure
        without a value in this run (JSON null) fails its threshold (``= n/a``).

    Raises
    ------
    ArgumentError
        A malformed expression, an unknown figure, or a figure that is not a number.
    """
    flat = flatten(figures)
    failed = []
    for expr in exprs:
        t = parse_requirement(expr, option)
        v = _lookup(flat, t, option)
        if v is None or not t.met(v):
            shown = "n/a" if v is None else f"{v:.6g}"
            failed.append(f"{t.figure} = {shown} (required {t.op} {t.value:g})")
    return failed


def requirement_verdicts(
    figures: Mapping[str, Any], given: Sequence[str], failed_named: Sequence[str], option: str = "--require"
) -> dict[str, bool]:
    """Whether each requirement ``given`` is met, in the order given (the ``requirements`` of a ``--json``).

    A named requirement (``hover``, ``full-actuation``) is met unless it is in ``failed_named``; a threshold
    ``FIGURE<op>VALUE`` is checked on ``figures`` (:func:`check_requirements`).
    """
    verdicts = {}
    for r in given:
        verdicts[r] = not check_requirements(figures, [r], option) if is_threshold(r) else r not in failed_named
    return verdicts
