"""Strict reader of design-sweep files (``smqtool design sweep|optimize``), YAML -> validated mapping.

A sweep file names a base design, the parameters that generate candidates, the
metrics to record, constraints and objectives (reference: ``docs/studio.md``).
Reading follows the rules of design files: unknown keys, wrong shapes,
non-finite or out-of-range numbers are rejected with one
``FILE: field.path: problem`` line (:class:`~smqtool.errors.DesignError`).

This module checks the file's structure and the syntax of constraints and
objectives; whether a metric name exists is checked by the layer that
computes metrics (:mod:`smqtool.studio`), with the same file and field.
"""

from __future__ import annotations

import math
import re
from decimal import Decimal
from pathlib import Path
from typing import Any

from smqtool.errors import DesignError
from smqtool.io.loader import load_yaml, resolve_design_path
from smqtool.io.locate import designs_dir, resolve_named_file, sweeps_dir
from smqtool.io.schema import Reader, join
from smqtool.registry import OPERATORS, REQUIREMENTS, Threshold, parse_threshold

__all__ = ["PARAMETERS", "MAX_BUDGET", "DEFAULT_BUDGET", "load_sweep", "parse_sweep"]

#: Named parameters: (lower bound, upper bound, integer) of any value they may take.
PARAMETERS: dict[str, tuple[float, float, bool]] = {
    "polygon.n": (3, 12, True),
    "polygon.side_m": (0.05, 20.0, False),
    "polygon.circumradius_m": (0.05, 20.0, False),
    "bar.n": (2, 12, True),
    "bar.spacing_m": (0.05, 20.0, False),
    "tilt.outward_deg": (0.0, 60.0, False),
    "tilt.inward_deg": (0.0, 60.0, False),
    "joint_range_deg": (0.5, 89.5, False),
    "max_thrust_N": (0.01, 1.0e4, False),
    "quad_mass_kg": (0.001, 1.0e3, False),
    "frame_mass_kg": (0.001, 1.0e4, False),
}
#: Bounds of a ``design.<dotted path>`` scalar (the design loader then checks the value itself).
DESIGN_SCALAR_BOUND = 1.0e6
#: Default and largest candidate budget.
DEFAULT_BUDGET = 2000
MAX_BUDGET = 1_000_000
SAMPLING_METHODS = ("random", "sobol")
_METRIC_RE = r"[A-Za-z_][A-Za-z0-9_.\-\[\]]*"
_DESIGN_PATH = re.compile(r"^design\.[A-Za-z_][A-Za-z0-9_]*(?:\[\d+\]|\.[A-Za-z_][A-Za-z0-9_]*)*$")
_TOP_REQUIRED = ("name", "base", "parameters")
_TOP_OPTIONAL = (
    "description",
    "require",
    "frame_model",
    "sampling",
    "budget",
    "tasks",
    "task_options",
    "metrics",
    "constraints",
    "objectives",
    "best",
    "optimizer",
    "uncertainty",
)


def load_sweep(path: str | Path) -> dict[str, Any]:
    """Read and validate a sweep file.

    Parameters
    ----------
    path : str or Path
        A sweep file, or the name of one: ``./designs/sweeps/<name>.yaml`` first, then the bundled
        ``designs/sweeps/<name>.yaml`` (:func:`~smqtool.io.locate.resolve_named_file`).

    Returns
    -------
    dict
        The validated mapping (see :func:`parse_sweep`).

    Raises
    ------
    DesignError
        ``FILE: field: problem`` for any malformed or out-of-range entry.
    """
    p = resolve_named_file(path, sweeps_dir(), "sweep", DesignError)
    return parse_sweep(load_yaml(p), str(p), p.resolve().parent)


def _bounded(r: Reader, node: Any, path: str, lo: float, hi: float, integer: bool) -> float:
    x = r.number(node, path, ge=lo, le=hi)
    if integer and (not isinstance(node, int) or isinstance(node, bool)):
        raise r.fail(path, f"must be an integer, got {node!r}")
    return x


def _limits(name: str) -> tuple[float, float, bool]:
    if name.startswith("design."):
        return (-DESIGN_SCALAR_BOUND, DESIGN_SCALAR_BOUND, False)
    return PARAMETERS[name]


def _parameter(r: Reader, name: str, node: Any, budget: int) -> dict[str, Any]:
    path = join("parameters", name)
    if name not in PARAMETERS and not _DESIGN_PATH.match(name):
        known = ", ".join(PARAMETERS)
        raise r.fail(path, f"unknown parameter (one of: {known}, or design.<dotted path of a scalar>)")
    lo, hi, integer = _limits(name)
    m = r.mapping(node, path, required=(), optional=("values", "range", "bounds"))
    if len(m) != 1:
        raise r.fail(path, "give exactly one of values, range, bounds")
    kind = next(iter(m))
    sub = join(path, kind)
    out: dict[str, Any] = {"name": name, "field": path, "kind": kind, "integer": integer}
    if kind == "values":
        seq = r.sequence(m[kind], sub, min_len=1)
        out["values"] = [_bounded(r, v, join(sub, k), lo, hi, integer) for k, v in enumerate(seq)]
        if len(set(out["values"])) != len(out["values"]):
            raise r.fail(sub, "values must be distinct")
        return out
    if kind == "range":
        rg = r.mapping(m[kind], sub, required=("start", "stop", "step"))
        start = _bounded(r, rg["start"], join(sub, "start"), lo, hi, integer)
        stop = _bounded(r, rg["stop"], join(sub, "stop"), lo, hi, integer)
        step = _bounded(r, rg["step"], join(sub, "step"), 0.0, hi - lo if hi > lo else 1.0, integer)
        if step <= 0.0:
            raise r.fail(join(sub, "step"), "must be > 0")
        if stop < start:
            raise r.fail(join(sub, "stop"), f"must be >= start ({start:g})")
        count = int(math.floor((stop - start) / step * (1 + 1e-12) + 1e-9)) + 1
        if count > budget:
            raise r.fail(sub, f"gives {count} values, more than the budget of {budget} candidates")
        # exact decimal steps from the shortest reprs: 0.1 + 5 x 0.1 is 0.6, not 0.6000000000000001
        d0, ds = Decimal(repr(start)), Decimal(repr(step))
        out["values"] = [float(d0 + k * ds) for k in range(count)]
        return out
    seq = r.sequence(m[kind], sub, min_len=2)
    if len(seq) != 2:
        raise r.fail(sub, f"must be [low, high], got {len(seq)} items")
    low = _bounded(r, seq[0], join(sub, 0), lo, hi, integer)
    high = _bounded(r, seq[1], join(sub, 1), lo, hi, integer)
    if not high > low:
        raise r.fail(join(sub, 1), f"must be > low ({low:g})")
    out["low"], out["high"] = low, high
    return out


def _condition(r: Reader, node: Any, path: str) -> dict[str, Any]:
    text = r.string(node, path)
    t = parse_threshold(text)  # the grammar of --require (smqtool.registry)
    if isinstance(t, Threshold):
        if abs(t.value) > 1.0e12:
            raise r.fail(path, f"threshold must be finite and within +-1e12, got {t.value:g}")
        return {"text": text.strip(), "field": path, "metric": t.figure, "op": t.op, "value": t.value}
    b = parse_threshold(text, bare=True)
    if isinstance(b, Threshold):  # a bare yes/no metric: 'METRIC' or 'not METRIC'
        return {"text": text.strip(), "field": path, "metric": b.figure, "op": "true" if b.value else "false"}
    ops = " ".join(OPERATORS)
    raise r.fail(path, f"cannot read constraint {text!r} (write 'METRIC OP NUMBER' with OP one of {ops}, or 'METRIC')")


def _objective(r: Reader, node: Any, path: str) -> dict[str, Any]:
    m = r.mapping(node, path, required=(), optional=("minimize", "maximize"))
    if len(m) != 1:
        raise r.fail(path, "give exactly one of minimize, maximize")
    sense = next(iter(m))
    metric = r.string(m[sense], join(path, sense)).strip()
    return {"sense": sense, "metric": metric, "field": join(path, sense)}


def _frame_model(r: Reader, node: Any) -> dict[str, Any]:
    fm = r.mapping(node, "frame_model", required=("hub_mass_kg", "arm_mass_kg_per_m"), optional=("hub_inertia_kgm2",))
    out: dict[str, Any] = {
        "hub_mass_kg": r.number(fm["hub_mass_kg"], "frame_model.hub_mass_kg", ge=0.0, le=1.0e4),
        "arm_mass_kg_per_m": r.number(fm["arm_mass_kg_per_m"], "frame_model.arm_mass_kg_per_m", ge=0.0, le=1.0e3),
        "hub_inertia_kgm2": [1.0e-4, 1.0e-4, 2.0e-4],
    }
    if "hub_inertia_kgm2" in fm:
        v = r.vector(fm["hub_inertia_kgm2"], "frame_model.hub_inertia_kgm2")
        for k, x in enumerate(v):
            if not 0.0 < x <= 1.0e4:
                raise r.fail(join("frame_model.hub_inertia_kgm2", k), f"must be in (0, 1e4], got {x:g}")
        out["hub_inertia_kgm2"] = [float(x) for x in v]
    if out["hub_mass_kg"] + out["arm_mass_kg_per_m"] <= 0.0:
        raise r.fail("frame_model", "hub_mass_kg and arm_mass_kg_per_m cannot both be 0 (a frame has mass)")
    return out


def _optimizer(r: Reader, node: Any) -> dict[str, Any]:
    o = r.mapping(node, "optimizer", required=(), optional=("seed", "maxiter", "popsize", "tol"))
    return {
        "seed": int(_bounded(r, o.get("seed", 0), "optimizer.seed", 0, 2**32 - 1, True)),
        "maxiter": int(_bounded(r, o.get("maxiter", 30), "optimizer.maxiter", 1, 10_000, True)),
        "popsize": int(_bounded(r, o.get("popsize", 8), "optimizer.popsize", 1, 1000, True)),
        "tol": r.number(o.get("tol", 0.01), "optimizer.tol", ge=0.0, le=1.0),
    }


def _task_options(r: Reader, node: Any) -> dict[str, Any]:
    t = r.mapping(node, "task_options", required=(), optional=("rate_hz", "grid", "safety"))
    out: dict[str, Any] = {"rate_hz": 100.0, "grid": 200, "safety": 0.1}
    if "rate_hz" in t:
        out["rate_hz"] = r.number(t["rate_hz"], "task_options.rate_hz", ge=1.0, le=1.0e4)
    if "grid" in t:
        out["grid"] = int(_bounded(r, t["grid"], "task_options.grid", 2, 5000, True))
    if "safety" in t:
        out["safety"] = r.number(t["safety"], "task_options.safety", ge=0.0, lt=1.0)
    return out


def _keys(node: Any) -> tuple[str, ...]:
    """The string keys of a mapping node (anything else: none, so the mapping check reports it)."""
    return tuple(k for k in node if isinstance(k, str)) if isinstance(node, dict) else ()


def _tasks(r: Reader, node: Any, base_dir: Path | None) -> dict[str, str]:
    t = r.mapping(node, "tasks", required=(), optional=_keys(node))
    out: dict[str, str] = {}
    for name, v in t.items():
        if not re.fullmatch(r"[A-Za-z0-9_\-]+", name):
            raise r.fail(join("tasks", name), "task names may use letters, digits, '-' and '_' only")
        f = Path(r.string(v, join("tasks", name)))
        if not f.is_absolute() and base_dir is not None:
            f = base_dir / f
        if not f.is_file():
            raise r.fail(join("tasks", name), f"no such task file {str(f)!r}")
        out[name] = str(f)
    return out


def _uncertainty(r: Reader, node: Any, base_dir: Path | None) -> str:
    """The uncertainty file of the robust metrics: a path (relative to the sweep file) or a bundled name."""
    name = r.string(node, "uncertainty")
    f = Path(name) if base_dir is None or Path(name).is_absolute() else base_dir / name
    try:
        return str(resolve_named_file(f if f.is_file() else name, designs_dir() / "uncertainty", "uncertainty file"))
    except DesignError as exc:
        raise r.fail("uncertainty", exc.problem) from None


def parse_sweep(doc: Any, source: str, base_dir: Path | None = None) -> dict[str, Any]:
    """Validate a parsed sweep document.

    Parameters
    ----------
    doc : Any
        The parsed YAML.
    source : str
        File name for error messages.
    base_dir : Path, optional
        Folder relative paths (base design, task files) are resolved against.

    Returns
    -------
    dict
        Keys ``source, name, description, base, require, frame_model (dict or None),
        parameters (list of dict: name, field, kind, integer, values | low, high),
        sampling (dict or None), budget (int or None), tasks ({name: path}),
        task_options, metrics (list of dict: metric, field), constraints (list of
        dict: text, field, metric, op, value), objectives (list of dict: sense,
        metric, field), optimizer (seed, maxiter, popsize, tol), best``.
    """
    r = Reader(source)
    top = r.mapping(doc, "", required=_TOP_REQUIRED, optional=_TOP_OPTIONAL)
    out: dict[str, Any] = {"source": source, "name": r.string(top["name"], "name")}
    out["description"] = r.string(top.get("description", ""), "description")
    base = r.string(top["base"], "base")
    cand = Path(base) if base_dir is None or Path(base).is_absolute() else base_dir / base
    try:
        out["base"] = str(resolve_design_path(cand if cand.is_file() else base))
    except DesignError as exc:
        raise r.fail("base", exc.problem) from None
    budget = None
    if "budget" in top:
        budget = int(_bounded(r, top["budget"], "budget", 1, MAX_BUDGET, True))
    out["budget"] = budget
    req = r.sequence(top.get("require", ["hover"]), "require")
    for k, v in enumerate(req):
        if r.string(v, join("require", k)) not in REQUIREMENTS:
            raise r.fail(join("require", k), f"unknown requirement {v!r} (one of: {', '.join(REQUIREMENTS)})")
    out["require"] = list(dict.fromkeys(req))
    out["frame_model"] = _frame_model(r, top["frame_model"]) if "frame_model" in top else None
    pnode = r.mapping(top["parameters"], "parameters", required=(), optional=_keys(top["parameters"]))
    if not pnode:
        raise r.fail("parameters", "needs at least one parameter")
    out["parameters"] = [_parameter(r, str(k), v, budget or MAX_BUDGET) for k, v in pnode.items()]
    out["sampling"] = None
    if "sampling" in top:
        s = r.mapping(top["sampling"], "sampling", required=("method", "samples"), optional=("seed",))
        method = r.string(s["method"], "sampling.method")
        if method not in SAMPLING_METHODS:
            raise r.fail("sampling.method", f"must be one of {', '.join(SAMPLING_METHODS)}, got {method!r}")
        samples = int(_bounded(r, s["samples"], "sampling.samples", 1, MAX_BUDGET, True))
        seed = int(_bounded(r, s.get("seed", 0), "sampling.seed", 0, 2**32 - 1, True))
        out["sampling"] = {"method": method, "samples": samples, "seed": seed}
    out["tasks"] = _tasks(r, top["tasks"], base_dir) if "tasks" in top else {}
    out["uncertainty"] = _uncertainty(r, top["uncertainty"], base_dir) if "uncertainty" in top else None
    out["task_options"] = _task_options(r, top.get("task_options", {}))
    mets = r.sequence(top.get("metrics", []), "metrics")
    out["metrics"] = [
        {"metric": r.string(v, join("metrics", k)).strip(), "field": join("metrics", k)} for k, v in enumerate(mets)
    ]
    cons = r.sequence(top.get("constraints", []), "constraints")
    out["constraints"] = [_condition(r, v, join("constraints", k)) for k, v in enumerate(cons)]
    objs = r.sequence(top.get("objectives", []), "objectives")
    out["objectives"] = [_objective(r, v, join("objectives", k)) for k, v in enumerate(objs)]
    out["optimizer"] = _optimizer(r, top.get("optimizer", {}))
    out["best"] = int(_bounded(r, top.get("best", 5), "best", 0, 1000, True))
    return out
