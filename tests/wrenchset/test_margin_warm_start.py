"""The hover margin's ray iterations warm-start within one call, and give what cold rays give.

Each start of :func:`smqtool.wrenchset.margin.wrench_margin_bracket` iterates rays along the last
ray's normal: the next ray starts its continuation from that normal (never from another call's).
"""

from __future__ import annotations

import numpy as np
import pytest

from smqtool.allocation.batch import allocate_batch
from smqtool.io import load_design
from smqtool.wrenchset.margin import wrench_margin_bracket
from smqtool.wrenchset.rays import FastRayShooter


class _Recorder(FastRayShooter):
    """A fast shooter that records each ray's warm start, or drops it (``cold``)."""

    def __init__(self, platform, cold: bool = False) -> None:
        super().__init__(platform)
        self.cold, self.starts, self.steps = cold, [], 0

    def bracket(self, U0, direction, start=None):
        self.starts.append(start)
        br = super().bracket(U0, direction, start=None if self.cold else start)
        self.steps += br.steps
        return br


@pytest.mark.parametrize("name", ["s4q-square", "s6q-hexagon"])
def test_the_margin_rays_warm_start_and_agree_with_cold_ones(name):
    P = load_design(name).platform
    G = np.array([0.0, 0, -P.mbar * P.gravity, 0, 0, 0]) + np.array([0.5, -0.3, 0.2, 0.05, 0.02, -0.03])
    Lam = allocate_batch(P, G[None]).Lambda[0]
    warm, cold = _Recorder(P), _Recorder(P, cold=True)
    mw = wrench_margin_bracket(P, G, Lam, shooter=warm)
    mc = wrench_margin_bracket(P, G, Lam, shooter=cold)
    assert sum(s is not None for s in warm.starts) > 0  # the iterations reuse the previous normal
    assert warm.steps < cold.steps  # and that saves Newton steps
    assert mw.value == pytest.approx(mc.value, rel=1e-7)
    assert mw.lower <= mw.value + 1e-12 and mc.lower <= mc.value + 1e-12
    assert wrench_margin_bracket(P, G, Lam).value == mw.value  # the same without a shooter given
