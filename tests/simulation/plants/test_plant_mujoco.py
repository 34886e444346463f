"""The ``mujoco`` plant in the closed loop (``plants.mujoco_adapter``): agreement, the stop, the records."""

from __future__ import annotations

import numpy as np
import pytest

from smqtool.control.saturation import NearestFeasible, Projection
from smqtool.geometry.so3 import log_so3_many, rot_from_ypr
from smqtool.io.loader import load_design
from smqtool.simulation import simulate
from smqtool.simulation.loop import run_setup as _setup
from smqtool.simulation.scenario.spec import EventSpec, ScenarioSpec
from smqtool.trajectory.tasks.task import load_task

pytest.importorskip("mujoco")


def _rotations(ypr):
    return np.array([rot_from_ypr(*a) for a in ypr])


def test_mujoco_follows_the_rigid_plant_with_its_assumptions():
    """Ideal joints at the CoMs, no lag, fast attitude loops, no noise: 20 s S3Q rectangle within 1 mm, 0.05 deg."""
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    sc = ScenarioSpec(duration=20.0, thrust_lag=0.0, low_level_bandwidth=200.0, low_level_damping=0.8)
    a = simulate(p, task, sc, plant="rigid")
    b = simulate(p, task, sc, plant="mujoco")
    assert a.metrics.completed and b.metrics.completed and a.series.t.size == b.series.t.size == 10001
    assert np.abs(a.series.x - b.series.x).max() <= 1e-3
    rel = np.einsum("kji,kjl->kil", _rotations(a.series.ypr), _rotations(b.series.ypr))
    assert np.degrees(np.linalg.norm(log_so3_many(rel), axis=1).max()) <= 0.05
    # and the two differ: the multibody model is not the reduced one
    assert np.abs(a.series.x - b.series.x).max() > 1e-6
    m = b.metrics.to_dict()
    assert m["plant"] == "mujoco" and m["joint_time_on_stop_s"] == [0.0] * p.n
    assert m["joint_peak_stop_torque_Nm"] == [0.0] * p.n
    assert b.series.on_stop is not None and not b.series.on_stop.any()


class _Bypass:
    """No infeasibility policy: the unconstrained min-norm thrust vectors Lambda = -B^+ U (may leave the cones)."""

    def __init__(self, platform):
        self._P = np.linalg.pinv(-platform.B)
        self._n = platform.n

    def __call__(self, U):
        return Projection(U=U, Lambda=(self._P @ U).reshape(self._n, 3), distance=0.0)


@pytest.mark.parametrize("policy, bound_deg", [("bypass", None), ("project", 1.0)])
def test_frame_flip_without_the_infeasibility_policy(monkeypatch, policy, bound_deg):
    """A 20 N side push on a hovering S3Q asks for tilts beyond the 32 deg cones.

    Passing those commands on, the stops' torque tips the frame past 30 deg; with the
    projection of :mod:`smqtool.control.saturation` the frame stays within 1 deg.
    """
    p = load_design("s3q-prototype").platform
    ev = EventSpec(0.5, 2.0, np.array([20.0, 0.0, 0.0]), np.zeros(3), "world", "com")
    sc = ScenarioSpec(duration=3.0, events=(ev,), thrust_lag=0.0, low_level_bandwidth=200.0)
    monkeypatch.setattr(_setup, "NearestFeasible", _Bypass if policy == "bypass" else NearestFeasible)
    r = simulate(p, load_task("s3q-hover"), sc, plant="mujoco")
    assert r.metrics.infeasible_steps > 50
    peak = np.degrees(r.series.e_att.max())
    torque = r.metrics.joint_peak_stop_torque_Nm
    assert torque is not None and all(np.isfinite(torque))
    if bound_deg is None:
        assert peak > 30.0 and max(torque) > 1.0
        assert r.series.on_stop is not None and r.series.on_stop.any()
    else:
        assert r.metrics.completed and peak <= bound_deg


def test_loop_state_is_the_plants_state():
    """The loop's lean state after a step equals MujocoPlant.state() (frame, thrust, tilt, stops), also on a stop."""
    from smqtool.simulation.plants.mujoco_adapter import MujocoLoopPlant

    rng = np.random.default_rng(8)
    p = load_design("s3q-tilted").platform
    plant = MujocoLoopPlant(p, 1e-3, ScenarioSpec())
    L0 = plant.thrust_vectors(np.zeros((p.n, 3))).copy()
    for push, dt in ((0.3, 4e-3), (6.0, 0.1)):  # inside the cones, then far beyond them
        Lam = L0 + push * rng.normal(size=(p.n, 3))
        plant.step(Lam, lambda t, s: np.array([1.0, 0.0, -0.5, 0.0, 0.1, 0.0]), dt, 0.0)
        ref = plant.sim.state()
        got = plant._now
        for a, b in ((got.frame.x, ref.frame.x), (got.frame.R, ref.frame.R), (got.frame.v, ref.frame.v),
                     (got.frame.w, ref.frame.w), (got.thrust_vectors, ref.thrust_vectors), (got.tilt, ref.tilt),
                     (got.stop_torque, ref.stop_torque)):  # fmt: skip
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(got.on_stop, ref.on_stop)
    assert ref.on_stop.any()
