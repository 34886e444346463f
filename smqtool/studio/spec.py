"""The sweep specification (built from the mapping :func:`smqtool.io.sweep_file.load_sweep` returns).

Checks what the file reader cannot: metric names, ``design.<path>`` parameters
against the base design, and consistent geometry parameters. Every problem is a
:class:`~smqtool.errors.DesignError` naming the sweep file and the field.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from smqtool.errors import DesignError
from smqtool.io.files import bundled_names, resolve_named_file, tasks_dir
from smqtool.io.loader import load_yaml
from smqtool.io.sweep_file import load_sweep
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

__all__ = ["Constraint", "FrameModel", "Objective", "Parameter", "SweepSpec", "TaskOptions", "build_spec", "read_spec"]


@dataclass(frozen=True)
class Parameter:
    """One swept parameter: ``values`` (a list or a range) or ``low``/``high`` bounds (sampled, optimised)."""

    name: str
    field: str
    kind: str
    integer: bool
    values: tuple[float, ...] = ()
    low: float = math.nan
    high: float = math.nan


@dataclass(frozen=True)
class Constraint:
    """``metric op value`` (op one of >= <= == != > <), or ``metric`` true / false (op ``true`` / ``false``)."""

    text: str
    field: str
    metric: str
    op: str
    value: float = math.nan

    def holds(self, x: float | bool | None) -> bool:
        """Verdict for a metric value (a missing value, None, never meets a constraint)."""
        if x is None or (isinstance(x, float) and math.isnan(x)):
            return False
        v = float(x)
        return {
            "true": v != 0.0,
            "false": v == 0.0,
            ">=": v >= self.value,
            "<=": v <= self.value,
            ">": v > self.value,
            "<": v < self.value,
            "==": v == self.value,
            "!=": v != self.value,
        }[self.op]

    def violation(self, x: float | bool | None) -> float:
        """How far a value is from meeting the constraint (0 when it holds; 1 for a missing value or a bool)."""
        if self.holds(x):
            return 0.0
        if x is None or self.op in ("true", "false", "==", "!="):
            return 1.0
        v = float(x)
        gap = abs(v - self.value) if math.isfinite(v) else 1.0e6
        return min(1.0e6, gap / (1.0 + abs(self.value)))


@dataclass(frozen=True)
class Objective:
    """Minimise or maximise one metric; ``sign`` turns it into a minimisation (+1 or -1)."""

    sense: str
    metric: str
    field: str

    @property
    def sign(self) -> float:
        return 1.0 if self.sense == "minimize" else -1.0


@dataclass(frozen=True)
class FrameModel:
    """Frame mass and inertia from size (docs/studio.md): a hub plus thin arms of a given mass per metre.

    Attributes
    ----------
    hub_mass : float
        Hub mass [kg], at the centroid of the attachment points.
    arm_mass_per_m : float
        Arm mass per metre of arm [kg/m].
    hub_inertia : tuple of 3 float
        Hub's own principal inertia [kg m^2] (F_O axes).
    """

    hub_mass: float
    arm_mass_per_m: float
    hub_inertia: tuple[float, float, float]


@dataclass(frozen=True)
class TaskOptions:
    """Sampling of the per-task metrics: certification rate [Hz], time-optimal grid intervals and safety."""

    rate_hz: float = 100.0
    grid: int = 200
    safety: float = 0.1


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
    optimizer: dict[str, Any]
    best: int
    extra: dict[str, Any] = field(default_factory=dict)
    #: The uncertainty file of the robust metrics (a path), or None.
    uncertainty: str | None = None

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
            },
            sort_keys=True,
            default=str,
        )
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _fail(m: dict[str, Any], fld: str, problem: str) -> DesignError:
    return DesignError(m["source"], fld, problem)


def _task_files(m: dict[str, Any], names: list[tuple[str, str]]) -> dict[str, str]:
    tasks = dict(m["tasks"])
    bundled = bundled_names(tasks_dir())
    for task, fld in names:
        if task in tasks:
            continue
        if task not in bundled:
            known = ", ".join(sorted(set(bundled) | set(tasks)))
            raise _fail(m, fld, f"unknown task {task!r} in metric (bundled or listed under tasks: {known})")
        tasks[task] = str(resolve_named_file(task, tasks_dir(), "task"))
    return tasks


def _check_metric(m: dict[str, Any], name: str, fld: str, tasks: list[tuple[str, str]]) -> None:
    if name in CHECK_METRICS or name in SET_METRICS or name in FAULT_METRICS:
        return
    tm = task_metric(name)
    if (name in ROBUST_METRICS or (tm is not None and tm[1] in ROBUST_TASK_METRICS)) and not m.get("uncertainty"):
        raise _fail(m, fld, f"metric {name!r} needs an uncertainty file: add 'uncertainty: FILE' to the sweep file")
    if name in ROBUST_METRICS:
        return
    if tm is not None:
        tasks.append((tm[0], fld))
        return
    hint = "a check-design --json figure (e.g. mass_kg, max_payload_kg, hover_margin), "
    hint += f"{', '.join(SET_METRICS[:2])}, robust.<figure>, fault_tolerant, faults.<figure>.min, "
    hint += f"or tasks.<task>.{{{','.join(TASK_METRICS)}}}"
    raise _fail(m, fld, f"unknown metric {name!r} (use {hint})")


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


def _check_parameters(m: dict[str, Any], params: list[Parameter], base_doc: Any) -> None:
    names = {p.name: p.field for p in params}
    for p in params:
        if p.name.startswith("design.") and not _design_scalar(base_doc, p.name):
            raise _fail(m, p.field, f"{p.name[7:]!r} is not a number in the base design {m['base']}")
    groups = (("polygon.n", ("polygon.side_m", "polygon.circumradius_m")), ("bar.n", ("bar.spacing_m",)))
    for n_name, sizes in groups:
        given = [s for s in sizes if s in names]
        layout = n_name.split(".")[0]
        if (n_name in names or given) and (n_name not in names or len(given) != 1):
            first = names.get(n_name) or names[given[0]]
            need = " or ".join(sizes)
            raise _fail(m, first, f"a {layout} layout needs {n_name} and exactly one of {need}")
    for a, b in (("polygon.n", "bar.n"), ("tilt.outward_deg", "tilt.inward_deg")):
        if a in names and b in names:
            raise _fail(m, names[b], f"cannot be swept together with {a}")
    if "frame_mass_kg" in names and m["frame_model"] is not None:
        raise _fail(m, names["frame_mass_kg"], "frame mass comes from frame_model here; sweep one or the other")


def build_spec(m: dict[str, Any]) -> SweepSpec:
    """Build and cross-check a :class:`SweepSpec` from the validated mapping of :func:`load_sweep`.

    Raises
    ------
    DesignError
        Unknown metric, unknown task, a ``design.<path>`` that is not a number
        of the base design, or inconsistent geometry parameters.
    """
    base_doc = load_yaml(Path(m["base"]))
    params = [
        Parameter(
            name=p["name"],
            field=p["field"],
            kind=p["kind"],
            integer=p["integer"],
            values=tuple(p.get("values", ())),
            low=p.get("low", math.nan),
            high=p.get("high", math.nan),
        )
        for p in m["parameters"]
    ]
    _check_parameters(m, params, base_doc)
    task_refs: list[tuple[str, str]] = []
    wanted: list[str] = list(DEFAULT_METRICS)
    for e in m["metrics"]:
        _check_metric(m, e["metric"], e["field"], task_refs)
        wanted.append(e["metric"])
    for c in m["constraints"]:
        _check_metric(m, c["metric"], c["field"], task_refs)
        wanted.append(c["metric"])
    for o in m["objectives"]:
        _check_metric(m, o["metric"], o["field"], task_refs)
        wanted.append(o["metric"])
    tasks = _task_files(m, task_refs)
    fm = m["frame_model"]
    return SweepSpec(
        source=m["source"],
        name=m["name"],
        description=m["description"],
        base=Path(m["base"]),
        base_doc=base_doc,
        require=tuple(m["require"]),
        frame_model=None
        if fm is None
        else FrameModel(fm["hub_mass_kg"], fm["arm_mass_kg_per_m"], tuple(fm["hub_inertia_kgm2"])),
        parameters=tuple(params),
        sampling=m["sampling"],
        budget=m["budget"],
        tasks={t: tasks[t] for t in sorted({t for t, _ in task_refs})},
        task_options=TaskOptions(**m["task_options"]),
        metrics=tuple(dict.fromkeys(wanted)),
        constraints=tuple(
            Constraint(c["text"], c["field"], c["metric"], c["op"], c.get("value", math.nan)) for c in m["constraints"]
        ),
        objectives=tuple(Objective(o["sense"], o["metric"], o["field"]) for o in m["objectives"]),
        optimizer=m["optimizer"],
        best=m["best"],
        uncertainty=m.get("uncertainty"),
    )


def read_spec(path: str | Path) -> SweepSpec:
    """Read, validate and cross-check a sweep file (:func:`load_sweep` then :func:`build_spec`)."""
    return build_spec(load_sweep(path))
