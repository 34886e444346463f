"""Hostile wrench sets and an independent check of batch allocations (shared by the soak benchmark and tests).

The check recomputes everything from Lambda with numpy, independently of the
solvers' own figures: (10) ``|B Lambda + U|_inf <= EQ_TOL max(1, |U|_inf)``, the
SOC-form cone (2) and the bound (12) to ``CONE_TOL`` on every feasible row, finite
numbers everywhere, and the documented filling of rows without an allocation
(zeros, +inf cost).
"""

from __future__ import annotations

import numpy as np

from smqtool.allocation.result import CONE_TOL, EQ_TOL
from smqtool.model.platform import Platform
from smqtool.wrenchset.support import support_point

KINDS = ("near-hover", "box", "log-uniform", "extreme", "denormal", "zero", "boundary")
#: Share of each kind in a set (boundary points are the expensive ones: many go to the SOCP).
SHARES = (0.30, 0.20, 0.20, 0.05, 0.05, 0.01, 0.19)


def _directions(platform: Platform, rng: np.random.Generator, m: int) -> np.ndarray:
    w = rng.normal(size=(m, 6))
    N = platform.actuation.unactuated
    if N.size:
        w -= (w @ N) @ N.T  # rank-5 designs: stay in range(B), where the set has a boundary
    return w / np.linalg.norm(w, axis=1, keepdims=True)


def hostile_wrenches(platform: Platform, rng: np.random.Generator, m: int) -> tuple[np.ndarray, np.ndarray]:
    """m wrenches (m, 6) [N, N m] of the kinds in :data:`KINDS`, and each row's kind index (m,)."""
    counts = np.floor(np.array(SHARES) * m).astype(int)
    counts[0] += m - counts.sum()
    fmax = float(platform.max_thrust.sum())
    tmax = float(np.sum(np.linalg.norm(platform.d, axis=1) * platform.max_thrust))
    parts = []
    for kind, k in zip(KINDS, counts, strict=True):
        if kind == "near-hover":
            W = platform.G() + rng.normal(size=(k, 6)) * np.r_[1.5, 1.5, 1.5, 0.2, 0.2, 0.2]
        elif kind == "box":
            W = rng.uniform(-1.0, 1.0, size=(k, 6)) * np.r_[[fmax] * 3, [tmax] * 3]
        elif kind == "log-uniform":
            W = 10.0 ** rng.uniform(-12, 12, size=(k, 1)) * _directions(platform, rng, k)
        elif kind == "extreme":
            W = rng.choice([-1e308, 0.0, 1e308], size=(k, 6))
        elif kind == "denormal":
            W = rng.choice([-5e-324, 0.0, 5e-324], size=(k, 6))
        elif kind == "zero":
            W = np.zeros((k, 6))
        else:  # on the boundary of the feasible set, scaled by 1 -+ 1e-9
            W = support_point(platform, _directions(platform, rng, k))
            W *= 1.0 + 1e-9 * rng.choice([-1.0, 1.0], size=(k, 1))
        parts.append(W)
    kinds = np.repeat(np.arange(len(KINDS)), counts)
    return np.ascontiguousarray(np.vstack(parts)), kinds


def check_batch(platform: Platform, W: np.ndarray, b) -> dict[str, int]:
    """Independent check of a BatchAllocation b of W: counts of bad rows by kind of fault, and undecided rows.

    ``nonfinite``: NaN anywhere, or a non-finite Lambda / cost on a feasible row, or a
    non-finite Lambda anywhere; ``equation``, ``cone``, ``bound``: feasible rows above the
    documented tolerances; ``filling``: rows without an allocation not filled as documented
    (zeros, +inf cost) or marked both feasible and undecided.
    """
    m, n = W.shape[0], platform.n
    f = b.feasible
    L = b.Lambda
    arrays = (L, b.cost, b.tilt, b.thrust_use, b.tilt_use)
    nonfinite = np.zeros(m, dtype=bool)
    for a in arrays:
        a2 = a.reshape(m, -1)
        nonfinite |= np.isnan(a2).any(axis=1)
    nonfinite |= ~np.isfinite(L.reshape(m, -1)).all(axis=1)
    nonfinite |= f & ~np.isfinite(b.cost)
    out = {"nonfinite": int(nonfinite.sum())}
    ok = f & ~nonfinite
    Lf = L[ok].reshape(-1, 3 * n)
    Uf = W[ok]
    eq = np.abs(Lf @ platform.B.T + Uf).max(axis=1) if Lf.size else np.zeros(0)
    out["equation"] = int(np.sum(eq > EQ_TOL * np.maximum(1.0, np.abs(Uf).max(axis=1))))
    Li = L[ok]
    nrm = np.linalg.norm(Li, axis=2)
    cone = nrm * np.cos(platform.joint_range) - np.sum(platform.p * Li, axis=2)
    out["cone"] = int(np.sum(cone.max(axis=1, initial=0.0) > CONE_TOL))
    out["bound"] = int(np.sum((nrm - platform.max_thrust).max(axis=1, initial=0.0) > CONE_TOL))
    empty = ~f
    bad_fill = empty & (L.reshape(m, -1).any(axis=1) | ~np.isposinf(b.cost) | b.tilt.any(axis=1))
    bad_fill |= f & b.undecided
    out["filling"] = int(bad_fill.sum())
    out["undecided"] = int(b.undecided.sum())
    return out


def bad_rows(counts: dict[str, int]) -> int:
    """Number of faults in the counts of :func:`check_batch` (undecided rows are not faults)."""
    return sum(v for k, v in counts.items() if k != "undecided")
