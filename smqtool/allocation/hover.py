"""Can a design hover at level attitude? The check ``simulate`` and ``run`` make before any work."""

from __future__ import annotations

import numpy as np

from smqtool.allocation.batch import allocate
from smqtool.allocation.result import AllocationStatus
from smqtool.errors import UndecidedError
from smqtool.model.platform import Platform

__all__ = ["hover_refusal"]


def hover_refusal(platform: Platform) -> str | None:
    """Why ``platform`` cannot hover at level attitude, or None when it can.

    The fast allocator decides the hover wrench G (``allocate(platform, platform.G())``, with its SOCP
    hand-over near the boundary); its status and reason are the answer.

    Returns
    -------
    str or None
        ``"cannot hover at level attitude: <name>'s hover wrench G (weight <w> N) is outside its feasible
        set; <solver>: <status>"``, or None.

    Raises
    ------
    UndecidedError
        No solver could decide the hover allocation.
    """
    res = allocate(platform, platform.G())
    if res.feasible:
        return None
    if res.status is AllocationStatus.UNDECIDED:
        raise UndecidedError(f"hover allocation of {platform.name}: {res.status_text}")
    weight = float(np.linalg.norm(platform.G()[:3]))
    return (
        f"cannot hover at level attitude: {platform.name}'s hover wrench G (weight {weight:.4g} N) is outside "
        f"its feasible set; {res.solver}: {res.status_text}"
    )
