"""Build a :class:`~smqtool.campaign.spec.CampaignSpec` from the files a user names (design, task, scenario, ...)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from smqtool.allocation.batch import SOLVERS
from smqtool.campaign.spec import MAX_RUNS, CampaignDraws, CampaignSpec, check_campaign, load_campaign_uncertainty
from smqtool.errors import ArgumentError, TaskError
from smqtool.io.loader import load_design, load_yaml
from smqtool.model.platform import Platform
from smqtool.simulation.loop.runner import PLANTS
from smqtool.simulation.scenario.inputs import check_duration
from smqtool.simulation.scenario.reader import check_faults, load_gains, parse_scenario, resolve_scenario_path
from smqtool.simulation.scenario.spec import ScenarioSpec
from smqtool.trajectory.tasks.task import Task, load_task

__all__ = ["build_campaign", "campaign_for", "check_arguments"]


def build_campaign(
    design: str,
    task: str,
    scenario: str | None = None,
    *,
    runs: int,
    uncertainty: str | None = None,
    plant: str = "rigid",
    solver: str = "auto",
    duration: float | None = None,
    gains: str | Path | None = None,
) -> CampaignSpec:
    """Load and check everything a campaign needs, before any run.

    Parameters
    ----------
    design, task : str
        File or bundled name.
    scenario : str, optional
        Scenario file or bundled name (default: ideal, noise-free); its ``seed`` is the base seed.
    runs : int
        1 to :data:`~smqtool.campaign.spec.MAX_RUNS`.
    uncertainty : str, optional
        Uncertainty file or bundled name, with an optional ``campaign`` section.
    plant, solver : str
    duration : float, optional
        Overrides the scenario's simulated time [s].
    gains : str or Path, optional
        A gains file: overrides the scenario's ``controller`` block (also in the reproduction files).

    Raises
    ------
    ArgumentError
        ``runs``, ``plant``, ``solver`` or ``duration`` impossible (naming the option).
    DesignError, TaskError
        A file, naming it and the field.
    """
    check_arguments(runs, plant, solver, duration)
    d = load_design(design)
    tk = load_task(task)
    inputs = [Path(d.path) if d.path else Path(design), Path(tk.spec.source)]
    return campaign_for(d.platform, tk, scenario, runs=runs, uncertainty=uncertainty, plant=plant, solver=solver,
                        duration=duration, gains=gains, refs=(design, task), inputs=inputs)  # fmt: skip


def check_arguments(runs: int, plant: str, solver: str, duration: float | None) -> None:
    """Refuse an impossible ``--runs``, ``--plant``, ``--solver`` or ``--duration`` before any file is read.

    Raises
    ------
    ArgumentError
        Naming the option and its allowed values.
    """
    if not 1 <= runs <= MAX_RUNS:
        raise ArgumentError("--runs", f"must be in [1, {MAX_RUNS:,}], got {runs}")
    if plant not in PLANTS:
        raise ArgumentError("--plant", f"unknown plant {plant!r} (one of: {', '.join(PLANTS)})")
    check_duration(duration)
    if solver not in SOLVERS:
        raise ArgumentError("--solver", f"unknown solver {solver!r} (one of: {', '.join(SOLVERS)})")


def campaign_for(
    platform: Platform,
    task: Task,
    scenario: str | None = None,
    *,
    runs: int,
    uncertainty: str | None = None,
    plant: str = "rigid",
    solver: str = "auto",
    duration: float | None = None,
    gains: str | Path | None = None,
    refs: tuple[str, str] = ("", ""),
    inputs: list[Path] | None = None,
) -> CampaignSpec:
    """The campaign of a design and a task already loaded (:func:`build_campaign`'s parameters; the studio's).

    ``refs`` are the design and the task as a user would name them in a reproduction command;
    ``inputs`` the files whose contents decide the rows (with the scenario, gains and uncertainty files).
    """
    doc: dict[str, Any] = {}
    inputs = list(inputs or [])
    if scenario is not None:
        path = resolve_scenario_path(scenario)
        raw = load_yaml(path, TaskError)
        sc = parse_scenario(raw, str(path))
        doc = dict(raw)
        inputs.append(path)
    else:
        sc = ScenarioSpec()
    if duration is not None:
        sc = replace(sc, duration=duration)
    if gains is not None:
        sc = replace(sc, gains=load_gains(gains))
        doc["controller"] = load_yaml(Path(gains), TaskError)
        inputs.append(Path(gains))
    u, draws = None, CampaignDraws()
    if uncertainty is not None:
        u, draws, upath = load_campaign_uncertainty(uncertainty)
        inputs.append(upath)
    spec = CampaignSpec(
        platform=platform, task=task, scenario=sc, plant=plant, solver=solver, runs=runs, uncertainty=u,
        draws=draws, design_ref=refs[0], task_ref=refs[1], scenario_ref=scenario or "", scenario_doc=doc,
        inputs=tuple(inputs),
    )  # fmt: skip
    check_faults(sc.faults, platform.n, spec.duration, source=sc.source or "scenario")
    check_campaign(u, draws, platform, sc, spec.duration)
    return spec
