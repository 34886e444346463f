"""The summary of a campaign's rows (:class:`~smqtool.campaign.result.CampaignSummary`)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from smqtool.campaign.result import CampaignSummary, RunRow
from smqtool.campaign.summary import SuccessCriterion, metric_stats, wilson

__all__ = ["WORST", "summarise", "worst_order"]

#: Worst runs listed in the summary and the report.
WORST = 5


def _number(v: object) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def worst_order(rows: Sequence[RunRow]) -> list[int]:
    """Run indices, worst first: failures, then runs that did not complete, then the largest ``position_max_m``."""

    def badness(r: RunRow) -> tuple[int, int, float, int]:
        v = r.metrics.get("position_max_m")
        x = float(v) if _number(v) and math.isfinite(float(v)) else math.inf  # type: ignore[arg-type]
        return (int(r.success), int(r.completed), -x, r.run)

    return [r.run for r in sorted(rows, key=badness)]


def summarise(rows: Sequence[RunRow], criterion: SuccessCriterion) -> CampaignSummary:
    """Per-metric statistics, the success rate with its Wilson 95 % interval, the worst runs."""
    n = len(rows)
    s = sum(r.success for r in rows)
    statuses: dict[str, int] = {}
    outcomes: dict[str, int] = {}
    for r in rows:
        statuses[r.status] = statuses.get(r.status, 0) + 1
        outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
    names = list(dict.fromkeys(k for r in rows for k in r.metrics))
    stats = {}
    for k in names:
        values = [r.metrics.get(k) for r in rows]
        if all(v is None or _number(v) for v in values):
            stats[k] = metric_stats([None if v is None else float(v) for v in values])
    return CampaignSummary(
        runs=n,
        successes=s,
        success_rate=s / n,
        wilson95=wilson(s, n),
        criterion=criterion.text,
        statuses=statuses,
        outcomes=outcomes,
        metrics=stats,
        worst=tuple(worst_order(rows)[:WORST]),
    )
