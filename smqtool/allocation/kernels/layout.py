"""Output row layout of every compiled allocation kernel, defined once for numba and Python.

Every kernel writes one float row per wrench, for n quadrotors::

    Lambda (3n) [N] | thrust (n) [N] | tilt (n) [rad] | thrust use (n) | tilt use (n) |
    violations (3) [N] | cost (1) [N^2] | active flags (2n) | number active (1) | extra

The shared part (everything before ``extra``) is written by
:func:`smqtool.allocation.kernels.core.finish_row`. ``violations`` are
``[max |B Lambda + U|, max cone violation, max bound violation]`` and the active
flags ``[thrust_i, joint_i]`` (1.0 / 0.0). The ``extra`` block is the solver's own:

barrier
    gamma (k) | warm-start gamma (k) | info (5), k = 3n - 6 (see :mod:`.barrier`);
dual
    z (6) | info (3) (see :mod:`.dual`);
closed form
    gamma or reason code | lo or quadrotor | hi or a^2/b^2 | w_b1 (4) (see :mod:`.closed_form`).

The offsets are njit functions inlined into the kernels; Python code uses
:func:`offsets`, which calls the same functions' pure-Python originals.
"""

from __future__ import annotations

from typing import NamedTuple

from numba import njit

__all__ = [
    "BARRIER_INFO",
    "DUAL_INFO",
    "CF_EXTRA",
    "Offsets",
    "barrier_extra",
    "count_at",
    "cost_at",
    "extra_at",
    "flags_at",
    "offsets",
    "thrust_at",
    "tilt_at",
    "tilt_use_at",
    "thrust_use_at",
    "viol_at",
    "width",
]

#: Lengths of the solver-specific info blocks.
BARRIER_INFO = 5
DUAL_INFO = 3
CF_EXTRA = 4


@njit(inline="always")
def thrust_at(n: int) -> int:
    """Offset of thrust |Lambda_i| (n) [N]: the start of the figures block."""
    return 3 * n


@njit(inline="always")
def tilt_at(n: int) -> int:
    """Offset of tilt_i (n) [rad]."""
    return 4 * n


@njit(inline="always")
def thrust_use_at(n: int) -> int:
    """Offset of |Lambda_i| / lambda_bar_i (n)."""
    return 5 * n


@njit(inline="always")
def tilt_use_at(n: int) -> int:
    """Offset of tilt_i / phi_i (n)."""
    return 6 * n


@njit(inline="always")
def viol_at(n: int) -> int:
    """Offset of the violations (3) [N]."""
    return 7 * n


@njit(inline="always")
def cost_at(n: int) -> int:
    """Offset of the cost 1/2 |Lambda|^2 (1) [N^2]."""
    return 7 * n + 3


@njit(inline="always")
def flags_at(n: int) -> int:
    """Offset of the active flags (2n)."""
    return 7 * n + 4


@njit(inline="always")
def count_at(n: int) -> int:
    """Offset of the number of active limits (1)."""
    return 9 * n + 4


@njit(inline="always")
def extra_at(n: int) -> int:
    """Offset of the solver-specific block."""
    return 9 * n + 5


@njit(inline="always")
def width(n: int, extra: int) -> int:
    """Row length with a solver-specific block of ``extra`` entries."""
    return 9 * n + 5 + extra


@njit(inline="always")
def barrier_extra(n: int) -> int:
    """Length of the barrier's block: gamma, warm gamma (k = 3n - 6 each) and info."""
    return 2 * (3 * n - 6) + BARRIER_INFO


class Offsets(NamedTuple):
    """Offsets of one row layout for n quadrotors (Python side; see the module docstring)."""

    n: int
    thrust: int
    tilt: int
    thrust_use: int
    tilt_use: int
    viol: int
    cost: int
    flags: int
    n_active: int
    extra: int
    width: int


def offsets(n: int, extra: int) -> Offsets:
    """The row layout for n quadrotors and a solver block of ``extra`` entries."""
    return Offsets(
        n,
        thrust_at.py_func(n),
        tilt_at.py_func(n),
        thrust_use_at.py_func(n),
        tilt_use_at.py_func(n),
        viol_at.py_func(n),
        cost_at.py_func(n),
        flags_at.py_func(n),
        count_at.py_func(n),
        extra_at.py_func(n),
        width.py_func(n, extra),
    )
