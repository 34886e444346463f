"""The sweep specification :class:`SweepSpec`, and :func:`read_spec`, which builds it from a sweep file.

:func:`smqtool.studio.sweep_file.read_sections` reads every key of the file into
its typed value (the entries' frozen dataclasses are defined there and
re-exported here); this module checks what needs more than one key (metric names
and the files they need, ``design.<path>`` parameters against the base design,
consistent geometry parameters) and builds the spec. Every problem is a
:class:`~smqtool.errors.DesignError` naming the sweep file and the field.

A new metric family is recognised, and told which sweep-file key it needs, in
:func:`_check_metric`.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smqtool.io.files import bundled_names, resolve_named_file, tasks_dir
from smqtool.io.loader import load_yaml
from smqtool.io.sweep_file import load_sweep, resolve_sweep_path
from smqtool.planning.route_metrics import route_problem
from smqtool.studio.campaign_metrics import CampaignSettings, check_campaign_metric
from smqtool.studio.metrics import (
    CHECK_METRICS,
    DEFAULT_METRICS,
    FAULT_METRICS,
    ROBUST_METRICS,
    ROBUST_TASK_METRICS,
    SET_METRICS,
    TASK_METRICS,
    task_metric,
)
from smqtool.studio.sweep_file import (
    Constraint,
    FrameModel,
    Objective,
    OptimizerOptions,
    Parameter,
    ReadState,
    TaskOptions,
    read_sections,
)

__all__ = [
    "Constraint",
    "FrameModel",
    "Objective",
    "OptimizerOptions",
    "Parameter",
    "SweepSpec",
    "TaskOptions",
    "parse_sweep",
    "read_spec",
]


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep (see docs/studio.md for every field)."""

    source: str
    name: str
    description: str
    base: Path
    base_doc: dict[str, Any]
    require: tuple[str, ...]
    frame_model: FrameModel | None
    parameters: tuple[Parameter, ...]
    sampling: dict[str, Any] | None
    budget: int | None
    tasks: dict[str, str]
    task_options: TaskOptions
    metrics: tuple[str, ...]
    constraints: tuple[Constraint, ...]
    objectives: tuple[Objective, ...]
    optimizer: OptimizerOptions
    best: int
    #: The uncertainty file of the robust metrics (a path), or None.
    uncertainty: str | None = None
    #: The ``campaign`` section of the campaign metrics (studio/campaign_metrics.py), or None.
    campaign: CampaignSettings | None = None

    def parameter_names(self) -> list[str]:
        return [p.name for p in self.parameters]

    def fingerprint(self) -> str:
        """Hash of everything that decides a candidate's row except its parameters (for resuming)."""
        task_text = {n: Path(p).read_text(encoding="utf-8") for n, p in sorted(self.tasks.items())}
        blob = json.dumps(
            {
                "base": self.base_doc,
                "require": self.require,
                "frame": None if self.frame_model is None else vars(self.frame_model),
                "tasks": task_text,
                "options": vars(self.task_options),
                "metrics": self.metrics,
                "uncertainty": None if self.uncertainty is None else Path(self.uncertainty).read_text(encoding="utf-8"),
                **({} if self.campaign is None else {"campaign": repr(self.campaign)}),  # old keys stay valid
            },
            sort_keys=True,
            default=str,
        )
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


# ---- cross-checks: what needs more than one key --------------------------------------------------------
def _check_metric(c: ReadState, name: str, fld: str, tasks: list[tuple[str, str]]) -> None:
    """Accept a metric name, or fail naming ``fld``; note the tasks it reads in ``tasks`` (task, field)."""
    if name in CHECK_METRICS or name in SET_METRICS or name in FAULT_METRICS or check_campaign_metric(c, name, fld):
        return
    if name.startswith("routes."):  # routes.<route>.planned_s (smqtool.planning.route_metrics)
        if (why := route_problem(name)) is not None:
            raise c.r.fail(fld, why)
        return
    tm = task_metric(name)
    if (name in ROBUST_METRICS or (tm is not None and tm[1] in ROBUST_TASK_METRICS)) and not c.got["uncertainty"]:
        raise c.r.fail(fld, f"metric {name!r} needs an uncertainty file: add 'uncertainty: FILE' to the sweep file")
    if name in ROBUST_METRICS:
        return
    if tm is not None:
        tasks.append((tm[0], fld))
        return
    hint = "a check-design --json figure (e.g. mass_kg, max_payload_kg, hover_margin), "
    hint += f"{', '.join(SET_METRICS[:2])}, robust.<figure>, fault_tolerant, faults.<figure>.min, "
    hint += f"tasks.<task>.{{{','.join(TASK_METRICS)}}} or campaign.<scenario>.success_rate"
    raise c.r.fail(fld, f"unknown metric {name!r} (use {hint})")


def _task_files(c: ReadState, refs: list[tuple[str, str]]) -> dict[str, str]:
    """The file of every task a metric reads (listed under ``tasks``, else bundled), by task name, sorted."""
    tasks = dict(c.got["tasks"])
    bundled = bundled_names(tasks_dir())
    for task, fld in refs:
        if task in tasks:
            continue
        if task not in bundled:
            known = ", ".join(sorted(set(bundled) | set(tasks)))
            raise c.r.fail(fld, f"unknown task {task!r} in metric (bundled or listed under tasks: {known})")
        tasks[task] = str(resolve_named_file(task, tasks_dir(), "task"))
    return {t: tasks[t] for t in sorted({t for t, _ in refs})}


def _design_scalar(doc: Any, path: str) -> bool:
    node = doc
    for tok in path.replace("[", ".[").split(".")[1:]:
        if tok.startswith("["):
            k = int(tok[1:-1])
            if not isinstance(node, list) or k >= len(node):
                return False
            node = node[k]
        else:
            if not isinstance(node, dict) or tok not in node:
                return False
            node = node[tok]
    return isinstance(node, (int, float)) and not isinstance(node, bool)


def _check_parameters(c: ReadState, base_doc: Any) -> None:
    params: tuple[Parameter, ...] = c.got["parameters"]
    names = {p.name: p.field for p in params}
    for p in params:
        if p.name.startswith("design.") and not _design_scalar(base_doc, p.name):
            raise c.r.fail(p.field, f"{p.name[7:]!r} is not a number in the base design {c.got['base']}")
    groups = (("polygon.n", ("polygon.side_m", "polygon.circumradius_m")), ("bar.n", ("bar.spacing_m",)))
    for n_name, sizes in groups:
        given = [s for s in sizes if s in names]
        layout = n_name.split(".")[0]
        if (n_name in names or given) and (n_name not in names or len(given) != 1):
            first = names.get(n_name) or names[given[0]]
            need = " or ".join(sizes)
            raise c.r.fail(first, f"a {layout} layout needs {n_name} and exactly one of {need}")
    for a, b in (("polygon.n", "bar.n"), ("tilt.outward_deg", "tilt.inward_deg")):
        if a in names and b in names:
            raise c.r.fail(names[b], f"cannot be swept together with {a}")
    if "frame_mass_kg" in names and c.got["frame_model"] is not None:
        raise c.r.fail(names["frame_mass_kg"], "frame mass comes from frame_model here; sweep one or the other")


def parse_sweep(doc: Any, source: str, base_dir: Path | None = None) -> SweepSpec:
    """Check a parsed sweep document and build its :class:`SweepSpec`.

    Parameters
    ----------
    doc : Any
        The parsed YAML (:func:`smqtool.io.sweep_file.load_sweep`).
    source : str
        File name for error messages.
    base_dir : Path, optional
        Folder relative paths (base design, task files, uncertainty file) are resolved against.

    Raises
    ------
    DesignError
        ``source: field: problem`` for any malformed or out-of-range entry
        (:func:`~smqtool.studio.sweep_file.read_sections`), an unknown metric or task, a
        ``design.<path>`` that is not a number of the base design, or inconsistent geometry parameters.
    """
    c = read_sections(doc, source, base_dir)
    base_doc = load_yaml(c.got["base"])
    _check_parameters(c, base_doc)
    refs: list[tuple[str, str]] = []
    wanted = list(DEFAULT_METRICS)
    named = list(c.got.pop("metrics")) + [(x.metric, x.field) for x in c.got["constraints"] + c.got["objectives"]]
    for metric, fld in named:
        _check_metric(c, metric, fld, refs)
        wanted.append(metric)
    c.got["tasks"] = _task_files(c, refs)
    return SweepSpec(source=source, base_doc=base_doc, metrics=tuple(dict.fromkeys(wanted)), **c.got)


def read_spec(path: str | Path) -> SweepSpec:
    """Read, validate and cross-check a sweep file.

    Parameters
    ----------
    path : str or Path
        A sweep file, or the name of one: ``./designs/sweeps/<name>.yaml`` first, then the bundled
        ``designs/sweeps/<name>.yaml`` (:func:`smqtool.io.sweep_file.resolve_sweep_path`).

    Raises
    ------
    DesignError
        ``FILE: field: problem`` (see :func:`parse_sweep`).
    """
    p = resolve_sweep_path(path)
    return parse_sweep(load_sweep(p), str(p), p.resolve().parent)
