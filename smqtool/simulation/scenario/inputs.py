"""The inputs of a closed-loop run (``simulate``, ``run``, campaigns): design, task, scenario, and the files used."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from smqtool.errors import ArgumentError
from smqtool.io.loader import Design, load_design
from smqtool.io.schema import MAX_MAGNITUDE
from smqtool.simulation.scenario.reader import load_gains, load_scenario
from smqtool.simulation.scenario.spec import ScenarioSpec
from smqtool.trajectory.tasks.task import Task, load_task

__all__ = ["check_duration", "load_inputs"]


def check_duration(duration: float | None) -> None:
    """Refuse a ``--duration`` outside (0, :data:`~smqtool.io.schema.MAX_MAGNITUDE`] s (NaN included).

    Raises
    ------
    ArgumentError
        Naming ``--duration``.
    """
    if duration is not None and not 0 < duration <= MAX_MAGNITUDE:
        raise ArgumentError("--duration", f"must be in (0, {MAX_MAGNITUDE:g}] s, got {duration:g}")


def load_inputs(
    design: str, task: str, scenario: str | None, gains: Path | None, duration: float | None
) -> tuple[Design, Task, ScenarioSpec, dict[str, Any]]:
    """The design, the task and the scenario (``gains`` and ``duration`` applied), and the files used by role.

    Parameters
    ----------
    design, task : str
        A file or the name of a bundled design or task (:mod:`smqtool.io.locate`).
    scenario : str or None
        A scenario file or bundled name; None: the default :class:`ScenarioSpec`.
    gains : Path or None
        A gains file (k_x, k_r, k_v, eta) that replaces the scenario's gains.
    duration : float or None
        Simulated time [s] that replaces the scenario's.

    Returns
    -------
    tuple
        ``(design, task, scenario, used)``, ``used`` mapping each role (``design``, ``task``, ``scenario``,
        ``gains``) to the file read.

    Raises
    ------
    ArgumentError
        An impossible ``duration`` (:func:`check_duration`), before any file is read.
    SmqError
        A file is missing or malformed (its reader's error).
    """
    check_duration(duration)
    d = load_design(design)
    tk = load_task(task)
    sc = load_scenario(scenario) if scenario is not None else ScenarioSpec()
    used: dict[str, Any] = {"design": d.path, "task": tk.spec.source}
    if scenario is not None:
        used["scenario"] = sc.source
    if gains is not None:
        sc = replace(sc, gains=load_gains(gains))
        used["gains"] = gains
    if duration is not None:
        sc = replace(sc, duration=duration)
    return d, tk, sc, used
