"""The campaign metrics of a candidate: ``campaign.<scenario>.success_rate`` (docs/campaigns.md, docs/studio.md).

A sweep file asks for them with a ``campaign`` section::

    campaign: {runs: 50, task: s3q-rectangle, success: ["position_max_m<=0.1"], plant: rigid, duration: 10}

(``task``: a bundled task or one listed under ``tasks``; ``plant`` default ``rigid``; ``success``
default: completed and never infeasible; ``duration`` default: the scenario's, else the task's) and
the metric ``campaign.<scenario>.success_rate``, ``<scenario>`` a scenario's name (``./designs/scenarios``
first, then bundled): the fraction of the ``runs`` closed-loop runs of the candidate that succeed.
Run k is run k of ``smqtool simulate DESIGN TASK --scenario S --runs N [--uncertainty FILE]`` with the
sweep's ``uncertainty`` file (and its ``campaign`` section): the same seeds and draws, so a
candidate's rate is the command's on its written design. A candidate's runs are flown one after the
other inside its evaluation (the candidate is already one task of the backend).
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from typing import Any

from smqtool.campaign.runner import success_count
from smqtool.campaign.setup import campaign_for
from smqtool.campaign.summary import parse_success
from smqtool.errors import ArgumentError, DesignError
from smqtool.io.files import bundled_names, resolve_named_file, scenarios_dir, tasks_dir
from smqtool.io.loader import Design
from smqtool.io.schema import join
from smqtool.trajectory import Task, load_task

__all__ = ["CampaignSettings", "campaign_metric", "campaign_values", "check_campaign_metric", "read_campaign"]

Value = float | bool | None
PLANTS = ("rigid", "quadrotors", "mujoco")
#: Largest ``runs`` per candidate.
MAX_RUNS = 100_000
_METRIC = re.compile(r"^campaign\.([A-Za-z0-9_\-]+)\.success_rate$")


@dataclass(frozen=True)
class CampaignSettings:
    """The sweep file's ``campaign`` section (module docstring); ``task`` is the task file's path."""

    runs: int
    task: str
    plant: str = "rigid"
    success: tuple[str, ...] = ()
    duration: float | None = None


def campaign_metric(name: str) -> str | None:
    """The scenario of a ``campaign.<scenario>.success_rate`` metric, else None."""
    m = _METRIC.match(name)
    return m.group(1) if m else None


def _task_file(c: Any, name: str) -> str:
    listed = dict(c.got.get("tasks") or {})
    if name in listed:
        return str(listed[name])
    if name in bundled_names(tasks_dir()):
        return str(resolve_named_file(name, tasks_dir(), "task"))
    known = ", ".join(sorted(set(bundled_names(tasks_dir())) | set(listed)))
    raise c.r.fail("campaign.task", f"unknown task {name!r} (bundled or listed under tasks: {known})")


def read_campaign(c: Any, node: Any) -> CampaignSettings:
    """Read the sweep file's ``campaign`` section (``c``: the sweep reader's state, ``tasks`` already read)."""
    r = c.r
    s = r.mapping(node, "campaign", required=("runs", "task"), optional=("plant", "success", "duration"))
    runs = s["runs"]
    if isinstance(runs, bool) or not isinstance(runs, int) or not 1 <= runs <= MAX_RUNS:
        raise r.fail("campaign.runs", f"must be an integer in [1, {MAX_RUNS:,}], got {runs!r}"[:120])
    plant = r.string(s.get("plant", "rigid"), "campaign.plant")
    if plant not in PLANTS:
        raise r.fail("campaign.plant", f"must be one of {', '.join(PLANTS)}, got {plant[:40]!r}")
    items = r.sequence(s.get("success", []), "campaign.success")
    success = tuple(r.string(v, join("campaign.success", k)) for k, v in enumerate(items))
    try:
        parse_success(success)
    except ArgumentError as exc:
        raise r.fail("campaign.success", exc.problem) from None
    duration = r.number(s["duration"], "campaign.duration", gt=0, le=1e6) if "duration" in s else None
    return CampaignSettings(runs, _task_file(c, r.string(s["task"], "campaign.task")), plant, success, duration)


def check_campaign_metric(c: Any, name: str, fld: str) -> bool:
    """Whether ``name`` is a campaign metric (fail naming ``fld`` when the sweep file cannot compute it)."""
    scenario = campaign_metric(name)
    if scenario is None:
        return False
    if c.got.get("campaign") is None:
        raise c.r.fail(fld, f"metric {name!r} needs a 'campaign: {{runs: N, task: TASK}}' section in the sweep file")
    try:
        resolve_named_file(scenario, scenarios_dir(), "scenario")
    except DesignError as exc:
        raise c.r.fail(fld, f"unknown scenario {scenario!r} in metric {name!r}: {exc.problem}") from None
    return True


@functools.lru_cache(maxsize=8)
def _task(path: str) -> Task:
    return load_task(path)


def campaign_values(design: Design, settings: Any) -> dict[str, Value]:
    """``campaign.<scenario>.success_rate`` for the metrics asked for (none asked: nothing is flown)."""
    cs: CampaignSettings | None = settings.campaign
    wanted = [(m, s) for m in settings.metrics if (s := campaign_metric(m)) is not None]
    if not wanted or cs is None:
        return {}
    criterion = parse_success(cs.success)
    out: dict[str, Value] = {}
    for metric, scenario in wanted:
        spec = campaign_for(design.platform, _task(cs.task), scenario, runs=cs.runs, uncertainty=settings.uncertainty,
                            plant=cs.plant, duration=cs.duration)  # fmt: skip
        out[metric] = success_count(spec, criterion) / cs.runs
    return out
