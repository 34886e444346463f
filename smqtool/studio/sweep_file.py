"""Sweep files (``smqtool design sweep|optimize``): the typed entries and the reader of every top-level key.

:mod:`smqtool.io.sweep_file` finds the file (by path or name) and parses its
strict YAML; :func:`read_sections` checks every key of the mapping with the
field readers of :mod:`smqtool.io.schema` and builds the entries' frozen
dataclasses (:class:`Parameter`, :class:`Constraint`, :class:`Objective`,
:class:`FrameModel`, :class:`TaskOptions`, :class:`OptimizerOptions`) directly.
:func:`smqtool.studio.spec.read_spec` then cross-checks what needs more than
one key and builds the :class:`~smqtool.studio.spec.SweepSpec`. Every problem is
one :class:`~smqtool.errors.DesignError` naming the file, the dotted field and
the problem (reference: ``docs/studio.md``).

A new top-level key is one entry of :data:`SECTIONS` (its name, its reader and
its value when the key is absent) and the
:class:`~smqtool.studio.spec.SweepSpec` field of the same name.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from decimal import Decimal
from pathlib import Path
from typing import Any

from smqtool.errors import DesignError
from smqtool.io.files import resolve_named_file
from smqtool.io.loader import resolve_design_path
from smqtool.io.locate import designs_dir
from smqtool.io.schema import Reader, join
from smqtool.limits import DEFAULT_RATE
from smqtool.registry import OPERATORS, REQUIREMENTS, Threshold, parse_threshold
from smqtool.studio.campaign_metrics import read_campaign

__all__ = [
    "ABSENT",
    "DEFAULT_BUDGET",
    "MAX_BUDGET",
    "PARAMETERS",
    "REQUIRED",
    "SECTIONS",
    "Constraint",
    "FrameModel",
    "Objective",
    "OptimizerOptions",
    "Parameter",
    "ReadState",
    "TaskOptions",
    "read_sections",
]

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
_DESIGN_PATH = re.compile(r"^design\.[A-Za-z_][A-Za-z0-9_]*(?:\[\d+\]|\.[A-Za-z_][A-Za-z0-9_]*)*$")
#: The "value when absent" of a required key (the mapping check reports it missing).
REQUIRED = object()
#: The "value when absent" of an optional key whose field is None when the key is absent.
ABSENT = object()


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

    rate_hz: float = DEFAULT_RATE
    grid: int = 200
    safety: float = 0.1


@dataclass(frozen=True)
class OptimizerOptions:
    """Differential evolution's settings (``design optimize``): seed, generations, population factor, tolerance."""

    seed: int = 0
    maxiter: int = 30
    popsize: int = 8
    tol: float = 0.01


@dataclass
class ReadState:
    """The reader, the sweep file's folder and the sections read so far (later sections may use earlier ones)."""

    r: Reader
    base_dir: Path | None
    got: dict[str, Any] = field(default_factory=dict)

    def path(self, name: str) -> Path:
        """A file named in the sweep file: absolute, or relative to the sweep file's folder."""
        return Path(name) if self.base_dir is None or Path(name).is_absolute() else self.base_dir / name


def _bounded(r: Reader, node: Any, path: str, lo: float, hi: float, integer: bool) -> float:
    x = r.number(node, path, ge=lo, le=hi)
    if integer and (not isinstance(node, int) or isinstance(node, bool)):
        raise r.fail(path, f"must be an integer, got {node!r}")
    return x


def _int(r: Reader, node: Any, path: str, lo: int, hi: int) -> int:
    return int(_bounded(r, node, path, lo, hi, True))


def _keys(node: Any) -> tuple[str, ...]:
    """The string keys of a mapping node (anything else: none, so the mapping check reports it)."""
    return tuple(k for k in node if isinstance(k, str)) if isinstance(node, dict) else ()


def _range_values(r: Reader, node: Any, sub: str, limits: tuple[float, float, bool], budget: int) -> tuple[float, ...]:
    lo, hi, integer = limits
    rg = r.mapping(node, sub, required=("start", "stop", "step"))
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
    return tuple(float(d0 + k * ds) for k in range(count))


def _parameter(r: Reader, name: str, node: Any, budget: int) -> Parameter:
    path = join("parameters", name)
    if name not in PARAMETERS and not _DESIGN_PATH.match(name):
        known = ", ".join(PARAMETERS)
        raise r.fail(path, f"unknown parameter (one of: {known}, or design.<dotted path of a scalar>)")
    limits = (-DESIGN_SCALAR_BOUND, DESIGN_SCALAR_BOUND, False) if name.startswith("design.") else PARAMETERS[name]
    lo, hi, integer = limits
    m = r.mapping(node, path, required=(), optional=("values", "range", "bounds"))
    if len(m) != 1:
        raise r.fail(path, "give exactly one of values, range, bounds")
    kind = next(iter(m))
    sub = join(path, kind)
    if kind == "values":
        seq = r.sequence(m[kind], sub, min_len=1)
        values = [_bounded(r, v, join(sub, k), lo, hi, integer) for k, v in enumerate(seq)]
        if len(set(values)) != len(values):
            raise r.fail(sub, "values must be distinct")
        return Parameter(name, path, kind, integer, values=tuple(values))
    if kind == "range":
        return Parameter(name, path, kind, integer, values=_range_values(r, m[kind], sub, limits, budget))
    seq = r.sequence(m[kind], sub, min_len=2)
    if len(seq) != 2:
        raise r.fail(sub, f"must be [low, high], got {len(seq)} items")
    low = _bounded(r, seq[0], join(sub, 0), lo, hi, integer)
    high = _bounded(r, seq[1], join(sub, 1), lo, hi, integer)
    if not high > low:
        raise r.fail(join(sub, 1), f"must be > low ({low:g})")
    return Parameter(name, path, kind, integer, low=low, high=high)


def _condition(r: Reader, node: Any, path: str) -> Constraint:
    text = r.string(node, path)
    t = parse_threshold(text)  # the grammar of --require (smqtool.registry)
    if isinstance(t, Threshold):
        if abs(t.value) > 1.0e12:
            raise r.fail(path, f"threshold must be finite and within +-1e12, got {t.value:g}")
        return Constraint(text.strip(), path, t.figure, t.op, t.value)
    b = parse_threshold(text, bare=True)
    if isinstance(b, Threshold):  # a bare yes/no metric: 'METRIC' or 'not METRIC'
        return Constraint(text.strip(), path, b.figure, "true" if b.value else "false")
    ops = " ".join(OPERATORS)
    raise r.fail(path, f"cannot read constraint {text!r} (write 'METRIC OP NUMBER' with OP one of {ops}, or 'METRIC')")


def _objective(r: Reader, node: Any, path: str) -> Objective:
    m = r.mapping(node, path, required=(), optional=("minimize", "maximize"))
    if len(m) != 1:
        raise r.fail(path, "give exactly one of minimize, maximize")
    sense = next(iter(m))
    return Objective(sense, r.string(m[sense], join(path, sense)).strip(), join(path, sense))


# ---- the top-level keys, one reader each: (c, node) -> the SweepSpec field's value ----------------------
def _base(c: ReadState, node: Any) -> Path:
    base = c.r.string(node, "base")
    cand = c.path(base)
    try:
        return resolve_design_path(cand if cand.is_file() else base)
    except DesignError as exc:
        raise c.r.fail("base", exc.problem) from None


def _require(c: ReadState, node: Any) -> tuple[str, ...]:
    req = c.r.sequence(node, "require")
    for k, v in enumerate(req):
        if c.r.string(v, join("require", k)) not in REQUIREMENTS:
            raise c.r.fail(join("require", k), f"unknown requirement {v!r} (one of: {', '.join(REQUIREMENTS)})")
    return tuple(dict.fromkeys(req))


def _frame_model(c: ReadState, node: Any) -> FrameModel:
    r, p = c.r, "frame_model"
    fm = r.mapping(node, p, required=("hub_mass_kg", "arm_mass_kg_per_m"), optional=("hub_inertia_kgm2",))
    hub = r.number(fm["hub_mass_kg"], join(p, "hub_mass_kg"), ge=0.0, le=1.0e4)
    arm = r.number(fm["arm_mass_kg_per_m"], join(p, "arm_mass_kg_per_m"), ge=0.0, le=1.0e3)
    inertia = (1.0e-4, 1.0e-4, 2.0e-4)
    if "hub_inertia_kgm2" in fm:
        v = r.vector(fm["hub_inertia_kgm2"], join(p, "hub_inertia_kgm2"))
        for k, x in enumerate(v):
            if not 0.0 < x <= 1.0e4:
                raise r.fail(join(join(p, "hub_inertia_kgm2"), k), f"must be in (0, 1e4], got {x:g}")
        inertia = (float(v[0]), float(v[1]), float(v[2]))
    if hub + arm <= 0.0:
        raise r.fail(p, "hub_mass_kg and arm_mass_kg_per_m cannot both be 0 (a frame has mass)")
    return FrameModel(hub, arm, inertia)


def _parameters(c: ReadState, node: Any) -> tuple[Parameter, ...]:
    pnode = c.r.mapping(node, "parameters", required=(), optional=_keys(node))
    if not pnode:
        raise c.r.fail("parameters", "needs at least one parameter")
    budget = c.got["budget"] or MAX_BUDGET
    return tuple(_parameter(c.r, str(k), v, budget) for k, v in pnode.items())


def _sampling(c: ReadState, node: Any) -> dict[str, Any]:
    r = c.r
    s = r.mapping(node, "sampling", required=("method", "samples"), optional=("seed",))
    method = r.string(s["method"], "sampling.method")
    if method not in SAMPLING_METHODS:
        raise r.fail("sampling.method", f"must be one of {', '.join(SAMPLING_METHODS)}, got {method!r}")
    samples = _int(r, s["samples"], "sampling.samples", 1, MAX_BUDGET)
    return {"method": method, "samples": samples, "seed": _int(r, s.get("seed", 0), "sampling.seed", 0, 2**32 - 1)}


def _tasks(c: ReadState, node: Any) -> dict[str, str]:
    t = c.r.mapping(node, "tasks", required=(), optional=_keys(node))
    out: dict[str, str] = {}
    for name, v in t.items():
        if not re.fullmatch(r"[A-Za-z0-9_\-]+", name):
            raise c.r.fail(join("tasks", name), "task names may use letters, digits, '-' and '_' only")
        f = c.path(c.r.string(v, join("tasks", name)))
        if not f.is_file():
            raise c.r.fail(join("tasks", name), f"no such task file {str(f)!r}")
        out[name] = str(f)
    return out


def _uncertainty(c: ReadState, node: Any) -> str:
    """The uncertainty file of the robust metrics: a path (relative to the sweep file) or a bundled name."""
    name = c.r.string(node, "uncertainty")
    f = c.path(name)
    try:
        return str(resolve_named_file(f if f.is_file() else name, designs_dir() / "uncertainty", "uncertainty file"))
    except DesignError as exc:
        raise c.r.fail("uncertainty", exc.problem) from None


def _task_options(c: ReadState, node: Any) -> TaskOptions:
    r = c.r
    t = r.mapping(node, "task_options", required=(), optional=("rate_hz", "grid", "safety"))
    d = TaskOptions()
    return TaskOptions(
        rate_hz=r.number(t["rate_hz"], "task_options.rate_hz", ge=1.0, le=1.0e4) if "rate_hz" in t else d.rate_hz,
        grid=_int(r, t["grid"], "task_options.grid", 2, 5000) if "grid" in t else d.grid,
        safety=r.number(t["safety"], "task_options.safety", ge=0.0, lt=1.0) if "safety" in t else d.safety,
    )


def _metrics(c: ReadState, node: Any) -> tuple[tuple[str, str], ...]:
    """The ``metrics`` entries as (metric, field); the spec's metrics are completed in :func:`parse_sweep`."""
    mets = c.r.sequence(node, "metrics")
    return tuple((c.r.string(v, join("metrics", k)).strip(), join("metrics", k)) for k, v in enumerate(mets))


def _each(c: ReadState, node: Any, path: str, read: Callable[[Reader, Any, str], Any]) -> tuple[Any, ...]:
    """``read`` applied to every item of the list at ``path``."""
    return tuple(read(c.r, v, join(path, k)) for k, v in enumerate(c.r.sequence(node, path)))


def _optimizer(c: ReadState, node: Any) -> OptimizerOptions:
    r, d = c.r, OptimizerOptions()
    o = r.mapping(node, "optimizer", required=(), optional=("seed", "maxiter", "popsize", "tol"))
    return OptimizerOptions(
        seed=_int(r, o.get("seed", d.seed), "optimizer.seed", 0, 2**32 - 1),
        maxiter=_int(r, o.get("maxiter", d.maxiter), "optimizer.maxiter", 1, 10_000),
        popsize=_int(r, o.get("popsize", d.popsize), "optimizer.popsize", 1, 1000),
        tol=r.number(o.get("tol", d.tol), "optimizer.tol", ge=0.0, le=1.0),
    )


#: Every top-level key, in reading order: (key, reader, value when absent). An absent key's default
#: node is read like a given one; ``ABSENT``: the field is None; ``REQUIRED``: the key must be given.
SECTIONS: tuple[tuple[str, Callable[[ReadState, Any], Any], Any], ...] = (
    ("name", lambda c, n: c.r.string(n, "name"), REQUIRED),
    ("description", lambda c, n: c.r.string(n, "description"), ""),
    ("base", _base, REQUIRED),
    ("budget", lambda c, n: _int(c.r, n, "budget", 1, MAX_BUDGET), ABSENT),
    ("require", _require, ["hover"]),
    ("frame_model", _frame_model, ABSENT),
    ("parameters", _parameters, REQUIRED),
    ("sampling", _sampling, ABSENT),
    ("tasks", _tasks, {}),
    ("uncertainty", _uncertainty, ABSENT),
    ("campaign", read_campaign, ABSENT),  # studio/campaign_metrics.py
    ("task_options", _task_options, {}),
    ("metrics", _metrics, []),
    ("constraints", lambda c, n: _each(c, n, "constraints", _condition), []),
    ("objectives", lambda c, n: _each(c, n, "objectives", _objective), []),
    ("optimizer", _optimizer, {}),
    ("best", lambda c, n: _int(c.r, n, "best", 0, 1000), 5),
)  # fmt: skip


def read_sections(doc: Any, source: str, base_dir: Path | None = None) -> ReadState:
    """Check the top-level mapping and read every key of :data:`SECTIONS`, in order.

    Parameters
    ----------
    doc : Any
        The parsed YAML (:func:`smqtool.io.sweep_file.load_sweep`).
    source : str
        File name for error messages.
    base_dir : Path, optional
        Folder relative paths (base design, task files, uncertainty file) are resolved against.

    Returns
    -------
    ReadState
        ``got``: every key's value (None for an absent :data:`ABSENT` key); ``metrics`` as
        (metric, field) pairs, completed by :func:`smqtool.studio.spec.parse_sweep`.

    Raises
    ------
    DesignError
        ``source: field: problem`` for any unknown key, malformed or out-of-range entry.
    """
    c = ReadState(Reader(source), base_dir)
    required = tuple(k for k, _, d in SECTIONS if d is REQUIRED)
    optional = tuple(k for k, _, d in SECTIONS if d is not REQUIRED)
    top = c.r.mapping(doc, "", required=required, optional=optional)
    for key, read, default in SECTIONS:
        c.got[key] = read(c, top[key] if key in top else default) if key in top or default is not ABSENT else None
    return c
