"""A task: a desired trajectory of the tracked point and attitude, ready to sample.

:func:`load_task` reads a task file (via :mod:`smqtool.trajectory.tasks.reader`) and
builds the evaluable trajectory (:mod:`~smqtool.trajectory.tasks.primitives`,
:mod:`~smqtool.trajectory.tasks.sampled` or, along the base task's path,
:mod:`~smqtool.trajectory.tasks.profile`). Time scaling (docs/conventions.md §7) is
:meth:`Task.retimed`: the same path flown as x_d(t / alpha).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.errors import ArgumentError, BudgetError
from smqtool.trajectory.tasks.bspline import BSplineTrajectory, build_bspline
from smqtool.trajectory.tasks.path import path_curve
from smqtool.trajectory.tasks.primitives import Kinematics, Primitive, build_primitive
from smqtool.trajectory.tasks.profile import ProfileTrajectory, build_profile
from smqtool.trajectory.tasks.reader import load_task_spec
from smqtool.trajectory.tasks.sampled import SampledTrajectory, build_sampled
from smqtool.trajectory.tasks.spec import BSplineSpec, ProfileSpec, SampledSpec, TaskSpec, WaypointsSpec

FloatArray = NDArray[np.float64]

__all__ = ["Task", "build_task", "load_task", "MAX_SAMPLES"]

#: Upper bound on the number of certification samples (memory guard: about 1 kB of arrays per sample).
MAX_SAMPLES = 200_000


@dataclass(frozen=True)
class Task:
    """A loaded task.

    Attributes
    ----------
    spec : TaskSpec
        The validated file contents.
    trajectory : Primitive or SampledTrajectory
        The evaluable motion.
    """

    spec: TaskSpec
    trajectory: Primitive | SampledTrajectory | ProfileTrajectory | BSplineTrajectory

    @property
    def name(self) -> str:
        """Task name."""
        return self.spec.name

    @property
    def point(self) -> str:
        """Tracked point: ``com`` or ``tool-tip``."""
        return self.spec.point

    @property
    def start(self) -> float:
        """Start time [s]."""
        return self.trajectory.start

    @property
    def duration(self) -> float:
        """Duration [s]."""
        return self.trajectory.duration

    @property
    def max_abs_roll(self) -> float:
        """Largest |roll| the task asks for [rad] (rank-5 designs cannot control roll)."""
        tr = self.trajectory
        if isinstance(tr, SampledTrajectory):
            return tr.max_abs_roll
        if isinstance(tr.spec, ProfileSpec | BSplineSpec):
            return float(np.abs(tr.evaluate(np.linspace(0.0, tr.duration, 201)).ypr[:, 2]).max())
        if isinstance(tr.spec, WaypointsSpec):
            return float(max(abs(w.ypr[2]) for w in tr.spec.points))
        return abs(float(tr.ypr[2]))

    @property
    def roll_field(self) -> str:
        """Where the roll is set, for messages (``attitude.roll_deg``, a waypoint, or a CSV column)."""
        tr = self.trajectory
        if isinstance(tr, SampledTrajectory) and tr.angle_splines:
            return f"{tr.spec.csv}: roll_deg"
        if isinstance(tr, Primitive) and isinstance(tr.spec, WaypointsSpec):
            for w in tr.spec.points:
                if abs(w.ypr[2]) > 0:
                    return w.roll_field or "attitude.roll_deg"
        return self.spec.attitude.field or "attitude.roll_deg"

    def times(self, samples: int | None = None, rate: float | None = None) -> FloatArray:
        """Uniform sample times over the task, both ends included.

        Parameters
        ----------
        samples : int, optional
            Number of samples N >= 2.
        rate : float, optional
            Sample rate [Hz]; N = ceil(duration * rate) + 1. Exactly one of
            ``samples`` and ``rate`` must be given.

        Returns
        -------
        ndarray, shape (N,)
            [s].

        Raises
        ------
        ArgumentError
            Not exactly one of ``samples``/``rate``, a rate that is not a finite number > 0, N < 2.
        BudgetError
            N > MAX_SAMPLES.
        """
        if (samples is None) == (rate is None):
            raise ArgumentError("samples/rate", "give exactly one of samples and rate")
        if samples is None:
            assert rate is not None
            if not (rate > 0 and math.isfinite(rate)):
                raise ArgumentError("rate", f"sample rate must be a finite number > 0, got {rate}")
            if not self.duration * rate < 1e15:  # before ceil(): duration * rate may be infinite
                raise BudgetError(
                    "rate",
                    f"more than {MAX_SAMPLES:,} samples ({self.duration:g} s at {rate:g} Hz) exceed the limit:"
                    " use fewer samples or a lower rate",
                )
            n = int(math.ceil(self.duration * rate - 1e-9)) + 1
        else:
            n = int(samples)
        if n < 2:
            raise ArgumentError("samples", f"need at least 2 samples, got {n}")
        if n > MAX_SAMPLES:
            name, how = ("samples", "") if rate is None else ("rate", f" ({self.duration:g} s at {rate:g} Hz)")
            raise BudgetError(
                name, f"{n} samples{how} exceed the limit of {MAX_SAMPLES:,}: use fewer samples or a lower rate"
            )
        return np.linspace(self.start, self.start + self.duration, n)

    def kinematics(self, t: ArrayLike) -> Kinematics:
        """Desired motion of the tracked point at times ``t`` (m,) [s]."""
        return self.trajectory.evaluate(t)

    def retimed(self, alpha: float) -> Task:
        """The same path flown as x_d(t / alpha) (docs/conventions.md §7)."""
        return build_task(self.spec.retimed(alpha))


def build_task(spec: TaskSpec) -> Task:
    """Build the evaluable trajectory of a task spec (reads the CSV of a sampled task).

    Raises
    ------
    TaskError
        Malformed CSV, or attitude given both in the task and in the CSV.
    """
    return Task(spec, _trajectory(spec))


def _trajectory(spec: TaskSpec) -> Primitive | SampledTrajectory | ProfileTrajectory | BSplineTrajectory:
    """The evaluable motion of a spec; a profile runs along its base task's path (built here first)."""
    tr = spec.trajectory
    if isinstance(tr, SampledSpec):
        return build_sampled(tr, spec.attitude.ypr, spec.attitude.given, spec.source)
    if isinstance(tr, BSplineSpec):
        return build_bspline(tr, spec.attitude.ypr)
    if isinstance(tr, ProfileSpec):
        base = _trajectory(tr.base)
        return build_profile(tr, path_curve(tr.base, base, base.start, base.duration), spec.source)
    return build_primitive(tr, spec.attitude.ypr)


def load_task(name_or_path: str | Path) -> Task:
    """Load a task file (path or bundled name in ``designs/tasks``) and build it."""
    return build_task(load_task_spec(name_or_path))
