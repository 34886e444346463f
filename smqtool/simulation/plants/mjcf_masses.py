"""True body masses and inertias of the MuJoCo model under a mass/inertia mismatch.

The ``rigid`` plant applies a scenario's mismatch to the reduced model's two
lumped parameters: the true total mass is ``s_m mbar`` (``mass_scale``) and the
true locked inertia about the system CoM is ``s_J Jbar`` (``inertia_scale``,
Eq. (4)), while the CoM x_c and the lever arms d_i stay the design's. The
multibody model has one mass per body, so :func:`scaled_bodies` distributes the
two scales as follows, with ``a = min(s_m, s_J)``:

* every body's mass (frame m_o and each quadrotor m_i) is multiplied by ``a``;
  the system CoM x_c does not move;
* the rest of the mass, ``(s_m - a) mbar`` (non-zero only when s_m > s_J), is a
  point mass welded to the frame at x_c (body ``frame_ballast``): the total is
  ``s_m mbar``, the CoM is still x_c, and the locked inertia about x_c does not
  change;
* with ``P = m_o (|x_c|^2 I - x_c x_c^T) + sum_i m_i (|d_i|^2 I - d_i d_i^T)``
  the point-mass part of the locked inertia (``Jbar = J_o + P``), which the
  scaled masses turn into ``a P``, the frame's own inertia becomes
  ``J_o' = s_J J_o + (s_J - a) P``, so the true locked inertia is
  ``J_o' + a P = s_J Jbar`` exactly. Both terms are inertias with
  non-negative weights, so J_o' is always physical;
* the quadrotors' own inertias J_i keep the design's values: they do not enter
  Jbar (the quadrotors turn freely on their joints), and the compiled attitude
  loops, which use the design's J_i, keep their bandwidth, as the
  ``quadrotors`` plant's loops do under a mismatch.

So with ``s_m <= s_J`` (the bundled scenarios: 1.05 and 1.2) all masses scale
by s_m and the frame's inertia takes the extra inertia; with ``s_m > s_J`` all
masses and the frame inertia scale by s_J and the extra mass sits at the CoM.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import ArgumentError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["BodyMasses", "point_mass_inertia", "scaled_bodies"]


@dataclass(frozen=True)
class BodyMasses:
    """Masses and inertias the MuJoCo bodies get.

    Attributes
    ----------
    frame_mass : float
        m_o' [kg], at the frame's CoM (its body origin).
    frame_inertia : ndarray, shape (3, 3)
        J_o' about the frame's CoM, F_O [kg m^2].
    quad_masses : ndarray, shape (n,)
        m_i' [kg].
    ballast_mass : float
        Point mass welded to the frame at x_c [kg]; 0 = none.
    """

    frame_mass: float
    frame_inertia: FloatArray
    quad_masses: FloatArray
    ballast_mass: float = 0.0


def point_mass_inertia(platform: Platform) -> FloatArray:
    """P, shape (3, 3), F_O [kg m^2]: the locked inertia about x_c of the frame's and quadrotors' point masses.

    ``P = m_o (|x_c|^2 I - x_c x_c^T) + sum_i m_i (|d_i|^2 I - d_i d_i^T)``, so that ``Jbar = J_o + P``.
    """
    c = platform.x_c
    d = platform.d
    P = platform.frame.mass * (c @ c * np.eye(3) - np.outer(c, c))
    outer = np.einsum("ij,ik->ijk", d, d)
    P = P + np.einsum("i,ijk->jk", platform.masses, np.einsum("ij,ij->i", d, d)[:, None, None] * np.eye(3) - outer)
    return np.asarray(0.5 * (P + P.T), dtype=float)


def scaled_bodies(platform: Platform, mass_scale: float = 1.0, inertia_scale: float = 1.0) -> BodyMasses:
    """Body masses that give total mass ``mass_scale * mbar`` and locked inertia ``inertia_scale * Jbar`` about x_c.

    See the module docstring for the distribution over the bodies.

    Parameters
    ----------
    platform : Platform
    mass_scale, inertia_scale : float
        The scenario's mismatch factors, in (0, 1000] (1 = the design's values).

    Returns
    -------
    BodyMasses

    Raises
    ------
    ArgumentError
        A factor is not a finite number in (0, 1000].
    """
    for name, s in (("mass_scale", mass_scale), ("inertia_scale", inertia_scale)):
        if not (math.isfinite(s) and 0.0 < s <= 1e3):
            raise ArgumentError(name, f"must be in (0, 1000], got {s:g}")
    if mass_scale == 1.0 and inertia_scale == 1.0:
        return BodyMasses(platform.frame.mass, platform.frame.inertia, platform.masses.copy())
    a = min(mass_scale, inertia_scale)
    J = inertia_scale * platform.frame.inertia + (inertia_scale - a) * point_mass_inertia(platform)
    return BodyMasses(
        frame_mass=a * platform.frame.mass,
        frame_inertia=0.5 * (J + J.T),
        quad_masses=a * platform.masses,
        ballast_mass=(mass_scale - a) * platform.mbar,
    )
