"""Closed-form support functions of the sectors K_i and of the feasible set (docs/conventions.md, Section 3).

The feasible control set is the Minkowski sum ``U = sum_i (-B_i K_i)`` with
``K_i = {x : p_i.x >= |x| cos phi_i, |x| <= lambda_bar_i}``, so its support
function splits: ``h_U(w) = sum_i h_{K_i}(-B_i^T w)``. Everything here is
vectorised over many directions at once.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.errors import ArgumentError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = [
    "BLOCKS",
    "projection_support",
    "projection_support_point",
    "sector_support",
    "support",
    "support_point",
    "support_point_sector",
]

#: Wrench blocks of U = [u_f; u_tau]: name -> slice of the 6-vector.
BLOCKS = {"force": slice(0, 3), "moment": slice(3, 6)}


def sector_support(v: ArrayLike, p: ArrayLike, phi: ArrayLike, lam_bar: ArrayLike) -> FloatArray:
    """Support function of spherical sectors, ``h_K(v) = max_{x in K} v.x``.

    ``h_K(v) = lambda_bar |v| cos(max(theta - phi, 0))`` when ``theta - phi < 90 deg``,
    else 0, with theta the angle between v and p.

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Directions [any unit].
    p : array_like, shape (..., 3)
        Unit cone axes (broadcast against v).
    phi : array_like, shape (...)
        Cone half-angles [rad].
    lam_bar : array_like, shape (...)
        Radii (thrust bounds) [N].

    Returns
    -------
    ndarray, shape (...)
        Support values [unit of v times N].
    """
    v = np.asarray(v, dtype=float)
    nv = np.linalg.norm(v, axis=-1)
    c = np.sum(v * np.asarray(p, dtype=float), axis=-1)
    # cos(theta) and sin(theta) without arccos (accurate near 0 and pi).
    s = np.sqrt(np.maximum(nv * nv - c * c, 0.0))
    phi = np.asarray(phi, dtype=float)
    cphi, sphi = np.cos(phi), np.sin(phi)
    # cos(theta - phi) * |v| = c cos(phi) + s sin(phi)
    edge = c * cphi + s * sphi
    inside = c >= nv * cphi  # theta <= phi
    val = np.where(inside, nv, np.maximum(edge, 0.0))
    return np.asarray(np.asarray(lam_bar, dtype=float) * val, dtype=float)


def support_point_sector(v: ArrayLike, p: ArrayLike, phi: float, lam_bar: float) -> FloatArray:
    """A maximiser of v.x over one sector K (an extreme point), shape (..., 3).

    Parameters
    ----------
    v : array_like, shape (..., 3)
    p : array_like, shape (3,)
        Unit cone axis.
    phi : float
        Half-angle [rad].
    lam_bar : float
        Radius [N].
    """
    v = np.asarray(v, dtype=float)
    p = np.asarray(p, dtype=float)
    nv = np.linalg.norm(v, axis=-1, keepdims=True)
    c = v @ p
    perp = v - c[..., None] * p
    sp = np.linalg.norm(perp, axis=-1, keepdims=True)
    u_perp = np.where(sp > 1e-15, perp / np.maximum(sp, 1e-300), 0.0)
    edge = np.cos(phi) * p + np.sin(phi) * u_perp
    inside = (c[..., None] >= nv * np.cos(phi)) & (nv > 0)
    on_edge = (v @ p) * np.cos(phi) + sp[..., 0] * np.sin(phi) > 0
    x = np.where(inside, v / np.maximum(nv, 1e-300), np.where(on_edge[..., None], edge, 0.0))
    return np.asarray(lam_bar * x, dtype=float)


def support(platform: Platform, W: ArrayLike) -> FloatArray:
    """Support function of the feasible control set U, ``h_U(w) = max_{U in U} w.U``.

    Parameters
    ----------
    platform : Platform
    W : array_like, shape (m, 6) or (6,)
        Directions ``w = [w_f; w_tau]`` in wrench space (F_O at x_c).

    Returns
    -------
    ndarray, shape (m,) or ()
        Support values [N when w is unit-free; force and moment parts use N and N m].
    """
    W = np.asarray(W, dtype=float)
    single = W.ndim == 1
    W2 = np.atleast_2d(W)
    wf, wt = W2[:, None, :3], W2[:, None, 3:]
    # -B_i^T w = -(w_f + S(d_i)^T w_tau) = -(w_f - d_i x w_tau)
    v = -(wf - np.cross(platform.d[None, :, :], wt))
    h = sector_support(v, platform.p[None], platform.joint_range[None], platform.max_thrust[None]).sum(axis=1)
    return h[0] if single else h


def _sector_directions(platform: Platform, W2: FloatArray) -> FloatArray:
    """``v_i = -B_i^T w`` for every direction and quadrotor, shape (m, n, 3)."""
    wf, wt = W2[:, None, :3], W2[:, None, 3:]
    return np.asarray(-(wf - np.cross(platform.d[None, :, :], wt)), dtype=float)


def support_point(platform: Platform, W: ArrayLike) -> FloatArray:
    """A maximiser of ``w.U`` over the feasible set: ``U* = -B Lambda*`` (docs/conventions.md, Section 3).

    Because U is the Minkowski sum of the images ``-B_i K_i``, a maximiser is
    ``-sum_i B_i x_i*`` with ``x_i*`` a maximiser of ``(-B_i^T w).x`` over K_i
    (:func:`support_point_sector`). ``w.U*`` equals :func:`support` exactly.

    Parameters
    ----------
    platform : Platform
    W : array_like, shape (m, 6) or (6,)
        Directions ``[w_f; w_tau]`` in wrench space (F_O at x_c).

    Returns
    -------
    ndarray, shape (m, 6) or (6,)
        Support points ``[u_f; u_tau]`` [N, N m], F_O at x_c; each is a point of U
        on its boundary.
    """
    W = np.asarray(W, dtype=float)
    single = W.ndim == 1
    W2 = np.atleast_2d(W)
    v = _sector_directions(platform, W2)
    U = np.zeros((W2.shape[0], 6))
    for i in range(platform.n):
        x = support_point_sector(
            v[:, i, :], platform.p[i], float(platform.joint_range[i]), float(platform.max_thrust[i])
        )
        U[:, :3] -= x
        U[:, 3:] -= np.cross(platform.d[i][None, :], x)
    return U[0] if single else U


def _embed(w: ArrayLike, block: str) -> FloatArray:
    if block not in BLOCKS:
        raise ArgumentError("block", f"must be one of {sorted(BLOCKS)}, not {block!r}")
    w3 = np.atleast_2d(np.asarray(w, dtype=float))
    W = np.zeros((w3.shape[0], 6))
    W[:, BLOCKS[block]] = w3
    return W


def projection_support(platform: Platform, w: ArrayLike, block: str) -> FloatArray:
    """Support function of the force set U_f or the moment set U_tau (projections of U).

    ``U_f = -sum_i K_i`` and ``U_tau = -sum_i S(d_i) K_i`` (docs/conventions.md, Section 3), so
    ``h_{U_f}(w) = h_U([w; 0])`` and ``h_{U_tau}(w) = h_U([0; w])``.

    Parameters
    ----------
    platform : Platform
    w : array_like, shape (m, 3) or (3,)
        Directions in the force (or moment) space, F_O.
    block : {"force", "moment"}

    Returns
    -------
    ndarray, shape (m,) or ()
        Support values [N for forces, N m for moments, per unit of w].
    """
    h = support(platform, _embed(w, block))
    return h[0] if np.asarray(w).ndim == 1 else h


def projection_support_point(platform: Platform, w: ArrayLike, block: str) -> FloatArray:
    """Maximiser of ``w.u`` over U_f or U_tau, shape (m, 3) or (3,) [N or N m], F_O."""
    pts = support_point(platform, _embed(w, block))[:, BLOCKS[block]]
    return pts[0] if np.asarray(w).ndim == 1 else pts
