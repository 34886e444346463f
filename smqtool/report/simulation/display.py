"""Display decimation of long time series: fewer points to draw, no peak and no flagged step lost.

A 20 s run logged at 500 Hz has 10 000 samples per trace, more than a figure's
width in pixels; drawing them all costs time and reads no better. The helpers here
keep, per bucket of consecutive samples, the minimum and the maximum (so a spike
is still drawn at its height), and every sample the caller flags (infeasible or
saturated steps) whatever the bucket size.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

__all__ = ["LINE_STYLES", "MAX_POINTS", "envelope_index", "sample_index", "trace_style"]

#: Line styles cycled over quadrotors (or designs): traces that coincide stay visible as overlapping dashes.
LINE_STYLES = ("-", "--", "-.", ":")
#: Points per trace above which traces are decimated for display (about twice a panel's width in pixels).
MAX_POINTS = 1600


def envelope_index(y: FloatArray, max_points: int = MAX_POINTS) -> IntArray:
    """Indices of the samples to draw: the first, the last, and each bucket's minimum and maximum.

    Parameters
    ----------
    y : ndarray, shape (m,) or (m, k)
        The trace(s) over time (any unit); with k columns, the union over the columns.
    max_points : int
        About this many points per trace are kept (m itself when m <= max_points).

    Returns
    -------
    ndarray of int, shape (p,)
        Sorted unique indices into the m samples.
    """
    y = np.asarray(y, dtype=float)
    m = y.shape[0]
    if m <= max_points:
        return np.arange(m)
    cols = y.reshape(m, -1)
    k = int(np.ceil(2 * m / max_points))  # two points per bucket
    nb = m // k
    keep = [np.array([0, m - 1]), np.arange(nb * k, m)]
    base = np.arange(nb) * k
    for c in range(cols.shape[1]):
        blocks = np.nan_to_num(cols[: nb * k, c], nan=0.0, posinf=np.finfo(float).max, neginf=-np.finfo(float).max)
        blocks = blocks.reshape(nb, k)
        keep += [base + blocks.argmin(axis=1), base + blocks.argmax(axis=1)]
        bad = ~np.isfinite(cols[:, c])
        if bad.any():  # a non-finite sample is a gap in the line: keep it so that the gap is drawn
            keep.append(np.flatnonzero(bad))
    return np.unique(np.concatenate(keep)).astype(np.intp)


def sample_index(m: int, max_points: int, flagged: BoolArray | None = None) -> IntArray:
    """Evenly strided indices (about ``max_points``) plus every flagged one, sorted.

    Parameters
    ----------
    m : int
        Number of samples.
    max_points : int
    flagged : ndarray of bool, shape (m,), optional
        Samples that must be kept whatever the stride (infeasible or saturated steps).

    Returns
    -------
    ndarray of int, shape (p,)
    """
    stride = max(1, int(np.ceil(m / max_points)))
    idx = np.arange(0, m, stride)
    if flagged is not None and flagged.any():
        idx = np.union1d(idx, np.flatnonzero(flagged))
    return idx.astype(np.intp)


def trace_style(i: int, lw: float = 1.1) -> dict[str, Any]:
    """Colour and line style of the i-th of several traces that may coincide (the quadrotors of a symmetric design)."""
    return {"color": f"C{i % 10}", "ls": LINE_STYLES[i % len(LINE_STYLES)], "lw": lw}
