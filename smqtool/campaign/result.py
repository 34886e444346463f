"""Result objects of a campaign: its rows, its summary and the whole outcome (frozen dataclasses)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from smqtool.campaign.summary import MetricStats

__all__ = ["CampaignResult", "CampaignSummary", "RunRow"]


@dataclass(frozen=True)
class RunRow:
    """One run of a campaign (one row of ``results.csv``).

    Attributes
    ----------
    run, seed : int
    params : dict of str to float or str
        The drawn parameters (column order).
    status, outcome, reason : str
        :class:`~smqtool.simulation.result.SimStatus` and :class:`~smqtool.simulation.result.Outcome`
        values, and why a run did not complete ("" when it did).
    stopped_at_s : float or None
        When a run that did not complete ended [s].
    success : bool
        The campaign's success criterion.
    metrics : dict of str to value
        The metric columns (:mod:`smqtool.campaign.table`).
    cells : tuple of str
        The row as written.
    """

    run: int
    seed: int
    params: dict[str, Any]
    status: str
    outcome: str
    reason: str
    stopped_at_s: float | None
    success: bool
    metrics: dict[str, Any]
    cells: tuple[str, ...]

    @property
    def completed(self) -> bool:
        """Whether the run simulated its whole duration."""
        return self.status == "completed"


@dataclass(frozen=True)
class CampaignSummary:
    """The figures of ``summary.json``.

    Attributes
    ----------
    runs, successes : int
    success_rate : float
        ``successes / runs``.
    wilson95 : (float, float)
        Wilson 95 % interval of the success rate.
    criterion : str
        The success criterion in words.
    statuses, outcomes : dict of str to int
        Runs per status and per outcome.
    metrics : dict of str to MetricStats
        Per numeric metric column.
    worst : tuple of int
        Run indices of the worst runs (failures first, then the largest ``position_max_m``), at most 5.
    """

    runs: int
    successes: int
    success_rate: float
    wilson95: tuple[float, float]
    criterion: str
    statuses: dict[str, int]
    outcomes: dict[str, int]
    metrics: dict[str, MetricStats]
    worst: tuple[int, ...]


@dataclass(frozen=True)
class CampaignResult:
    """Everything a campaign produced.

    Attributes
    ----------
    rows : tuple of RunRow
        One per run, in run order.
    summary : CampaignSummary
    evaluated, resumed : int
        Runs simulated by this call, and rows kept from an earlier call.
    run_cpu_s : float
        CPU time of the runs simulated by this call, inside ``simulate`` only (the simulating thread's), summed [s].
    parameter_names : tuple of str
    files : dict of str to Path
        ``results`` -> results.csv.
    """

    rows: tuple[RunRow, ...]
    summary: CampaignSummary
    evaluated: int
    resumed: int
    run_cpu_s: float
    parameter_names: tuple[str, ...]
    files: dict[str, Path] = field(default_factory=dict)
