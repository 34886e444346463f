"""smqtool: analysis and design of SmQ aerial platforms.

An SmQ platform is a rigid frame carried by n quadrotors on passive spherical
joints, each acting as a rotating thrust vector confined to a cone and a
magnitude bound. The theory is the SmQ paper; docs/conventions.md fixes the conventions the code uses.

This module is the curated Python API, the same answers as the commands::

    import smqtool
    d = smqtool.load_design("s3q-prototype")
    a = smqtool.assess(d)                      # check-design's figures
    a.capability.max_payload_kg                # [kg]
    c = smqtool.certify(d, "s3q-rectangle")    # certify-trajectory
    r = smqtool.simulate(d, "s3q-hover", "s3q-hover-lab")

Every function takes a design as a :class:`~smqtool.io.Design`, a
:class:`~smqtool.model.platform.Platform`, or a bundled name / file path, and a task as a
:class:`~smqtool.trajectory.Task` or a name / path. The result types are frozen dataclasses,
importable from here too (``smqtool.Certification``, ...). Everything is imported lazily, on first
use: ``import smqtool`` loads neither numpy nor numba.

Importing smqtool changes nothing process-wide: numba's LLVM level 1 (``NUMBA_OPT=1``, the shorter
first run) is chosen by the command-line entry point (:func:`smqtool.__main__.run`), so a notebook
keeps its own numba settings.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from smqtool.errors import DesignError, InfeasibleError, SmqError, SolverError, TaskError
from smqtool.limits import DEFAULT_DIRECTIONS, DEFAULT_RATE

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from smqtool.allocation import AllocationResult
    from smqtool.io import Design
    from smqtool.model.platform import Platform
    from smqtool.simulation import SimulationResult
    from smqtool.simulation.scenario.spec import ScenarioSpec
    from smqtool.studio import SweepOutcome
    from smqtool.studio.outputs import Comparison
    from smqtool.trajectory import Task
    from smqtool.trajectory.certify import Certification
    from smqtool.trajectory.time_scaling import TimeScaling
    from smqtool.trajectory.topp.reachability import ToppResult
    from smqtool.wrenchset import FeasibleSets
    from smqtool.wrenchset.assessment import DesignAssessment

__version__ = "0.1.0"


#: Result and input types, imported on first access: name -> module.
_TYPES = {
    "Design": "smqtool.io",
    "Platform": "smqtool.model.platform",
    "Task": "smqtool.trajectory",
    "ScenarioSpec": "smqtool.simulation.scenario.spec",
    "DesignAssessment": "smqtool.wrenchset.assessment",
    "FeasibleSets": "smqtool.wrenchset",
    "AllocationResult": "smqtool.allocation",
    "Certification": "smqtool.trajectory.certify",
    "TimeScaling": "smqtool.trajectory.time_scaling",
    "ToppLimits": "smqtool.trajectory.topp.reachability",
    "ToppResult": "smqtool.trajectory.topp.reachability",
    "SimulationResult": "smqtool.simulation",
    "Comparison": "smqtool.studio.outputs",
    "SweepOutcome": "smqtool.studio",
}

_FUNCTIONS = [
    "load_design",
    "load_task",
    "assess",
    "feasible_sets",
    "allocate",
    "certify",
    "time_scale",
    "time_optimal",
    "simulate",
    "compare",
    "sweep",
]

__all__ = [
    *_FUNCTIONS,
    *_TYPES,
    "DEFAULT_RATE",
    "DesignError",
    "InfeasibleError",
    "SmqError",
    "SolverError",
    "TaskError",
    "__version__",
]


def __getattr__(name: str) -> Any:
    """Import a result type on first access (PEP 562)."""
    if name in _TYPES:
        value = getattr(importlib.import_module(_TYPES[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'smqtool' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)


def _platform(design: Design | Platform | str | Path) -> Platform:
    """The platform of a Design, a Platform itself, or the design a name/path names."""
    from smqtool.io import Design
    from smqtool.model.platform import Platform

    if isinstance(design, Platform):
        return design
    if isinstance(design, Design):
        return design.platform
    return load_design(design).platform


def _task(task: Task | str | Path) -> Task:
    from smqtool.trajectory import Task

    return task if isinstance(task, Task) else load_task(task)


def load_design(spec: str | Path) -> Design:
    """Load a design file by path or bundled name (``s3q-prototype``, ...), validated strictly.

    A name is looked up in ``./designs/`` first, then in the bundled copy.

    Raises
    ------
    DesignError
        The file is missing, malformed or impossible (the message names the field).
    """
    from smqtool.io import load_design as _load

    return _load(spec)


def load_task(spec: str | Path) -> Task:
    """Load a task file by path or bundled name (``s3q-rectangle``, ...).

    Raises
    ------
    TaskError
        The file is missing, malformed or impossible.
    """
    from smqtool.trajectory import load_task as _load

    return _load(spec)


def assess(design: Design | Platform | str | Path, *, hover: str = "fast") -> DesignAssessment:
    """The figures of ``smqtool check-design``: actuation, hover allocation and capability.

    Parameters
    ----------
    design : Design, Platform, str or Path
    hover : {"fast", "socp"}
        Solver of the hover allocation: the fastest exact one, or the cvxpy reference.

    Returns
    -------
    DesignAssessment
        ``.actuation`` (rank, class), ``.hover`` (allocation at level attitude) and
        ``.capability`` (payload [kg], lateral forces [N], torques [N m], hover margin);
        ``.figures()`` gives them keyed as in ``check-design --json``.
    """
    from smqtool.wrenchset.assessment import assess_design

    return assess_design(design if not isinstance(design, str | Path) else load_design(design), hover=hover)


def feasible_sets(
    design: Design | Platform | str | Path, directions: int = DEFAULT_DIRECTIONS, refine: int = 4
) -> FeasibleSets:
    """The feasible force set U_f and moment set U_tau (Fig. 4), as ``feasible-set compute``.

    Parameters
    ----------
    design : Design, Platform, str or Path
    directions : int
        Support directions per set (inner and outer polytope bounds).
    refine : int
        Refinement rounds at the largest inner/outer gaps.

    Returns
    -------
    FeasibleSets
        ``.force`` [N] and ``.moment`` [N m] approximations, F_O at x_c, with inner and outer bounds.
    """
    from smqtool.wrenchset import feasible_sets as _sets

    return _sets(_platform(design), directions=directions, refine=refine)


def allocate(design: Design | Platform | str | Path, wrench: ArrayLike, solver: str = "auto") -> AllocationResult:
    """The minimum-norm thrust vectors producing ``wrench`` (optimal allocation, Eqs. (9)-(12)).

    Parameters
    ----------
    design : Design, Platform, str or Path
    wrench : array_like, shape (6,)
        U = [force; moment], F_O at x_c [N, N m]; the hover wrench is ``platform.G``.
    solver : str
        ``auto`` (the fastest exact solver), or a name of :data:`smqtool.allocation.SOLVERS`.

    Returns
    -------
    AllocationResult
        Its ``status`` (feasible or infeasible, with the reason) and thrusts ``Lambda`` [N], shape (n, 3).
    """
    from smqtool.allocation import allocate as _alloc

    return _alloc(_platform(design), wrench, solver=solver)


def certify(
    design: Design | Platform | str | Path, task: Task | str | Path, *, rate: float = DEFAULT_RATE, solver: str = "auto"
) -> Certification:
    """Is the task feasible at every instant? (``certify-trajectory``), sampled at ``rate`` [Hz]."""
    from smqtool.trajectory.certify import certify as _certify

    return _certify(_platform(design), _task(task), rate=rate, solver=solver)


def time_scale(
    design: Design | Platform | str | Path, task: Task | str | Path, *, rate: float = DEFAULT_RATE, solver: str = "auto"
) -> TimeScaling:
    """The uniform time scaling interval (0, beta_max] of the task (``certify-trajectory --time-scale``)."""
    from smqtool.trajectory.time_scaling import time_scale as _ts

    return _ts(_platform(design), _task(task), rate=rate, solver=solver)


def time_optimal(
    design: Design | Platform | str | Path,
    task: Task | str | Path,
    *,
    grid: int = 200,
    safety: float = 0.1,
    max_speed: float | None = None,
    max_accel: float | None = None,
) -> ToppResult:
    """The time-optimal retiming of the task's path (``certify-trajectory --time-optimal``).

    Parameters
    ----------
    design : Design, Platform, str or Path
    task : Task, str or Path
    grid : int
        Grid intervals N along the path (the command's ``--grid``, default 200).
    safety : float
        S in [0, 1): thrust bounds and joint ranges shrunk to (1 - S) (the command's default 0.1).
    max_speed, max_accel : float, optional
        Limits on the tracked point's speed [m/s] and acceleration [m/s^2], F_W.

    Returns
    -------
    ToppResult
        ``.duration`` [s] and the speed profile.

    Raises
    ------
    TaskError
        The task has no path to retime (hover).
    InfeasibleError
        No retiming exists.
    """
    from smqtool.trajectory.topp.path_dynamics import geometric_path
    from smqtool.trajectory.topp.reachability import ToppLimits
    from smqtool.trajectory.topp.reachability import time_optimal as _topp

    limits = ToppLimits(safety=safety, max_speed=max_speed, max_accel=max_accel)
    limits.validate()
    return _topp(_platform(design), geometric_path(_task(task)), grid, limits)


def simulate(
    design: Design | Platform | str | Path,
    task: Task | str | Path,
    scenario: ScenarioSpec | str | Path | None = None,
    *,
    plant: str = "rigid",
    solver: str = "auto",
) -> SimulationResult:
    """Fly the task in closed loop (``smqtool simulate``).

    Parameters
    ----------
    design : Design, Platform, str or Path
    task : Task, str or Path
    scenario : ScenarioSpec, str or Path, optional
        Noise, delay, events, limits; a bundled name such as ``s3q-hover-lab``. Default: ideal.
    plant : {"rigid", "quadrotors", "mujoco"}
    solver : str
        Allocation solver at the control rate.

    Returns
    -------
    SimulationResult
        ``.metrics`` (the ``metrics.json`` figures) and ``.series`` (the time series).
    """
    from smqtool.simulation import simulate as _sim
    from smqtool.simulation.scenario.reader import load_scenario
    from smqtool.simulation.scenario.spec import ScenarioSpec

    if scenario is None:
        sc = ScenarioSpec()
    else:
        sc = scenario if isinstance(scenario, ScenarioSpec) else load_scenario(scenario)
    return _sim(_platform(design), _task(task), sc, plant=plant, solver=solver)


def compare(
    designs: Sequence[str | Path],
    tasks: Sequence[str | Path] = (),
    *,
    directions: int = DEFAULT_DIRECTIONS,
    grid: int = 200,
) -> Comparison:
    """Designs side by side, figure by figure and task by task (``smqtool compare``).

    Parameters
    ----------
    designs : sequence of str or Path
        Design names or files.
    tasks : sequence of str or Path
        Tasks to certify, time-scale and retime on each design.
    directions : int
        Support directions per set for the set volumes.
    grid : int
        Grid intervals of the time-optimal retiming.

    Returns
    -------
    Comparison
        One row per figure, one value per design, with which is better.
    """
    from smqtool.studio.outputs import build_comparison

    return build_comparison([str(d) for d in designs], [str(t) for t in tasks], directions, grid)[0]


def sweep(
    sweep_file: str | Path, out: str | Path, *, workers: int | None = 0, budget: int | None = None
) -> SweepOutcome:
    """Evaluate a sweep file's candidates into ``out`` (``smqtool design sweep``; a rerun resumes).

    Parameters
    ----------
    sweep_file : str or Path
        Sweep file or bundled name (``polygon-payload``, ...), see docs/studio.md.
    out : str or Path
        Output folder (results table, Pareto front, best designs).
    workers : int or None
        0: serial in this process; N: a Dask LocalCluster of N processes; None: automatic.
    budget : int, optional
        Largest number of candidates.

    Returns
    -------
    SweepOutcome
        ``.rows`` (one per candidate), ``.pareto`` and ``.best``.
    """
    from smqtool.studio import open_backend, read_spec, run_sweep

    spec = read_spec(sweep_file)
    with open_backend(workers) as backend:
        return run_sweep(spec, Path(out), backend, budget=budget)
