"""Time-optimal retiming on edge designs (issue 22): the stage SOCPs work in normalised units.

In raw newtons the forward step on the S3Q prototype under 1000 g (thrust x 1000) ended in a Clarabel
solver error at stage 19 (``certify-trajectory ... --time-optimal`` exited 3).
"""

from __future__ import annotations

import pytest
import yaml

from smqtool.io.loader import parse_design
from smqtool.trajectory.tasks.task import load_task
from smqtool.trajectory.topp.path_dynamics import geometric_path
from smqtool.trajectory.topp.reachability import ToppLimits, time_optimal
from tests import edge_designs as E


def _platform(text: str):
    return parse_design(yaml.safe_load(text), "edge.yaml").platform


def _scaled(mass: float = 1.0, gravity: float = 1.0):
    """The prototype with masses x mass and gravity x gravity, thrust with the weight (hover as before)."""
    return _platform(
        E._text(
            "scaled",
            "scaled prototype",
            list(E._TRIANGLE),
            gravity=E._G * gravity,
            frame_mass=E._FRAME_MASS * mass,
            frame_j=tuple(j * mass for j in E._FRAME_J),  # type: ignore[arg-type]
            quad_mass=E._QUAD_MASS * mass,
            quad_j=tuple(j * mass for j in E._QUAD_J),  # type: ignore[arg-type]
            thrust=E._THRUST * mass * gravity,
        )
    )


@pytest.mark.parametrize("key", ["gravity-1000g", "kilometre", "gram-frame", "tiny-circle-50"])
def test_time_optimal_retiming_of_the_rectangle_on_edge_designs_finishes(key):
    res = time_optimal(_platform(E.edge_design(key)), geometric_path(load_task("s3q-rectangle")), grid=60, mvc=False)
    assert 0 < res.duration < 24.0


@pytest.mark.parametrize("mass", [1e-3, 1e3])
def test_time_optimal_duration_is_invariant_under_mass_scaling(mass):
    """Masses and thrust x s_m: every wrench and the set scale alike, so the profile is the same."""
    path = geometric_path(load_task("s3q-rectangle"))
    lim = ToppLimits(safety=0.1)
    ref = time_optimal(_scaled(), path, grid=60, limits=lim, mvc=False)
    got = time_optimal(_scaled(mass=mass), path, grid=60, limits=lim, mvc=False)
    assert got.duration == pytest.approx(ref.duration, rel=1e-6)
