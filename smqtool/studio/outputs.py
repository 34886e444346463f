"""What the studio computes for the comparison of designs (``smqtool compare``) and a sweep's best designs.

:func:`build_comparison` gives every row of ``compare`` by the studio's own metric functions
(:mod:`smqtool.studio.design_metrics`, :mod:`smqtool.studio.robust_metrics`): the same figure, the same
defaults and the same "infeasible" as ``design sweep``. :func:`set_outlines` gives the boundary points of
the set figure, :func:`best_design_sets` the feasible sets drawn in a sweep's report. The presentation is
:mod:`smqtool.report.compare` and :mod:`smqtool.report.documents.compare`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from smqtool.errors import ArgumentError
from smqtool.limits import DEFAULT_RATE
from smqtool.registry import figure

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.studio.sweep import SweepOutcome
    from smqtool.trajectory.tasks.task import Task
    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets

__all__ = ["FAULT_ROWS", "FIGURE_ROWS", "ROBUST_ROWS", "TASK_ROWS", "Comparison", "Row", "best_design_sets",
           "best_index", "build_comparison", "set_outlines"]  # fmt: skip

#: Sample rate of the task rows [Hz]: ``certify-trajectory``'s default.
TASK_RATE = DEFAULT_RATE

#: Design rows: (key, label, better) with better "larger" or "smaller" (the direction that wins).
FIGURE_ROWS: tuple[tuple[str, str, str], ...] = tuple(
    (key, figure(key).label, figure(key).better)
    for key in (
        "mass_kg", "rank", "condition_number", "max_payload_kg", "max_lateral_force_N.north",
        "max_lateral_force_N.east", "max_lateral_force_N.min_over_directions", "max_horizontal_force_N",
        "max_torque_Nm.roll", "max_torque_Nm.pitch", "max_torque_Nm.yaw", "hover_margin", "hover_margin_lower_bound",
    )
) + (
    ("sets.force.volume", "force set U_f volume, inner polytope [N^3]", "larger"),
    ("sets.moment.volume", "moment set U_tau volume, inner polytope [(N m)^3]", "larger"),
)  # fmt: skip
#: Rows of compare --uncertainty (the worst case over the set, check-design --uncertainty).
ROBUST_ROWS: tuple[tuple[str, str, str], ...] = (
    ("robust.hover_feasible", "worst case: hovers at every vertex", "larger"),
    ("robust.max_payload_kg", "worst case: max payload at CoM [kg]", "larger"),
    (
        "robust.max_lateral_force_N.min_over_directions",
        "worst case: max lateral force, min over directions [N]",
        "larger",
    ),
    ("robust.max_torque_Nm.yaw", "worst case: max pure torque, yaw [N m]", "larger"),
    ("robust.hover_margin", "worst case: hover margin [N]", "larger"),
)
#: Rows of compare --faults (the worst failure case, check-design --faults).
FAULT_ROWS: tuple[tuple[str, str, str], ...] = (
    ("fault_tolerant", "fault tolerant (full actuation and hover after any failure)", "larger"),
    ("faults.rank.min", "worst failure: rank B(d)", "larger"),
    ("faults.hover_margin.min", "worst failure: hover margin [N]", "larger"),
    ("faults.max_payload_kg.min", "worst failure: max payload at CoM [kg]", "larger"),
)
#: Task rows per task: (suffix, label, better).
TASK_ROWS: tuple[tuple[str, str, str], ...] = (
    ("certified", "certified", "larger"),
    ("alpha", "uniform time scale alpha (smaller = faster)", "smaller"),
    ("time_optimal_s", "time-optimal duration [s]", "smaller"),
)


@dataclass(frozen=True)
class Row:
    """One row of the comparison.

    Attributes
    ----------
    key : str
        Stable key (a ``check-design --json`` figure name, or ``task.<name>.<figure>``).
    label : str
    better : str
        ``"larger"`` or ``"smaller"``.
    values : tuple
        One value per design (float, bool, or None when it does not exist for that design).
    notes : tuple of str
        One note per design ("" or why the value is missing).
    """

    key: str
    label: str
    better: str
    values: tuple[float | bool | None, ...]
    notes: tuple[str, ...]


@dataclass(frozen=True)
class Comparison:
    """The comparison of several designs (rows in print order).

    Attributes
    ----------
    designs : tuple of str
        Design names (column headers).
    sources : tuple of str
        Their files.
    tasks : tuple of str
    rows : tuple of Row
    """

    designs: tuple[str, ...]
    sources: tuple[str, ...]
    tasks: tuple[str, ...]
    rows: tuple[Row, ...]


def best_index(row: Row) -> list[int]:
    """Indices of the designs with the best value of a row (ties included; none if no value)."""
    vals = [(i, float(v)) for i, v in enumerate(row.values) if v is not None and not isinstance(v, str)]
    vals = [(i, v) for i, v in vals if not math.isnan(v)]
    if not vals:
        return []
    best = max(v for _, v in vals) if row.better == "larger" else min(v for _, v in vals)
    tol = 1e-9 * max(1.0, abs(best)) if math.isfinite(best) else 0.0
    return [i for i, v in vals if abs(v - best) <= tol or v == best]


#: Boundary points per outline in the set figure.
_OUTLINE_POINTS = 180


def set_outlines(p: Platform) -> dict[str, np.ndarray]:
    """Boundary points of the N-E and N-D projections of U_f and U_tau (closed-form support points)."""
    from smqtool.wrenchset.support import projection_support_point

    th = np.linspace(0.0, 2 * np.pi, _OUTLINE_POINTS, endpoint=False)
    out = {}
    for block in ("force", "moment"):
        for plane, (a, b) in (("xy", (0, 1)), ("xz", (0, 2))):
            W = np.zeros((th.size, 3))
            W[:, a], W[:, b] = np.cos(th), np.sin(th)
            pts = projection_support_point(p, W, block)
            out[f"{block}:{plane}"] = pts[:, [a, b]]
    return out


def _task_rows(p: Platform, tk: Task, grid: int) -> dict[str, tuple[float | bool | None, str]]:
    """Certified?, alpha and time-optimal duration of one task: the studio's task metrics (one path, one default)."""
    from smqtool.studio.design_metrics import task_value
    from smqtool.studio.spec import TaskOptions

    opt = TaskOptions(rate_hz=TASK_RATE, grid=grid)
    out: dict[str, tuple[float | bool | None, str]] = {}
    for q in ("certified", "alpha", "time_optimal_s"):
        v = task_value(p, tk, q, opt)
        note = "n/a (no path to retime)" if v is None else ("inf: impossible" if v == float("inf") else "")
        out[q] = (v, note)
    return out


def _robust_rows(design: Any, uncertainty: str | None, faults: int) -> dict[str, tuple[Any, str]]:
    """The worst-case and failure rows of one design, by the studio's metric functions (one path)."""
    from smqtool.robust.faults import analyse_faults
    from smqtool.studio.robust_metrics import robust_values

    out: dict[str, tuple[Any, str]] = {}
    if uncertainty is not None:
        vals = robust_values(design, tuple(k for k, _, _ in ROBUST_ROWS), uncertainty)
        out |= {k: (v, "" if v is not None else "n/a (cannot hover at some vertex)") for k, v in vals.items()}
    if faults:
        fa = analyse_faults(design.platform, faults)
        worst = fa.worst()
        for key, _, _ in FAULT_ROWS:
            v = fa.fault_tolerant if key == "fault_tolerant" else worst[key.split(".")[1]]["min"]
            out[key] = (v, "" if v is not None else "n/a (cannot hover after some failure)")
    return out


def build_comparison(
    designs: list[str],
    tasks: list[str],
    directions: int,
    grid: int,
    uncertainty: str | None = None,
    faults: int = 0,
) -> tuple[Comparison, list[Any], list[FeasibleSets]]:
    """Compute every row of the comparison; also returns the platforms and their feasible sets (for the figures).

    ``uncertainty`` (a file or bundled name) adds the worst-case rows, ``faults`` (1 or 2) the failure rows.

    Raises
    ------
    ArgumentError
        Fewer than two designs, or one given twice (naming ``DESIGNS``), before any work.
    SmqError
        A file is missing or malformed (its reader's error; the uncertainty file before any design is read).
    """
    from smqtool.io.loader import load_design
    from smqtool.robust.uncertainty_file import load_uncertainty
    from smqtool.studio.design_metrics import metric_sets, set_volumes
    from smqtool.trajectory.tasks.task import load_task
    from smqtool.wrenchset.assessment import assess_design

    if len(designs) < 2:
        raise ArgumentError("DESIGNS", f"give at least two designs to compare, got {len(designs)}")
    if len(set(designs)) != len(designs):
        raise ArgumentError("DESIGNS", "a design is given twice")
    uncertainty = load_uncertainty(uncertainty).source if uncertainty is not None else None
    loaded = [load_design(d) for d in designs]
    tks = [load_task(t) for t in tasks]
    per: list[dict[str, tuple[Any, str]]] = []
    all_sets = []
    for d in loaded:
        a = assess_design(d, hover="fast")
        figs = a.figures()
        vals: dict[str, tuple[Any, str]] = {
            k: (figs.get(k), "" if k in figs else "n/a (cannot hover)") for k, _, _ in FIGURE_ROWS
        }
        all_sets.append(metric_sets(d.platform, directions))
        vals.update({k: (v, "" if v else "flat set (volume 0)") for k, v in set_volumes(all_sets[-1]).items()})
        for tk in tks:
            for k, v in _task_rows(d.platform, tk, grid).items():
                vals[f"tasks.{tk.name}.{k}"] = v
        vals.update(_robust_rows(d, uncertainty, faults))
        per.append(vals)
    rows: list[Row] = []
    keys = [(k, lab, b) for k, lab, b in FIGURE_ROWS]
    keys += list(ROBUST_ROWS) if uncertainty is not None else []
    keys += list(FAULT_ROWS) if faults else []
    keys += [(f"tasks.{tk.name}.{k}", f"{tk.name}: {lab}", b) for tk in tks for k, lab, b in TASK_ROWS]
    for key, label, better in keys:
        rows.append(Row(key, label, better, tuple(v[key][0] for v in per), tuple(v[key][1] for v in per)))
    names = tuple(d.platform.name for d in loaded)
    cmp = Comparison(names, tuple(str(d.path) for d in loaded), tuple(tk.name for tk in tks), tuple(rows))
    return cmp, [d.platform for d in loaded], all_sets


def best_design_sets(outcome: SweepOutcome) -> list[tuple[int, Path, FeasibleSets]]:
    """The feasible sets of a sweep's best designs (``best/*.yaml``), drawn in its report: (index, file, sets)."""
    from smqtool.io.loader import load_design
    from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

    return [(idx, path, feasible_sets(load_design(path).platform)) for idx, path in outcome.best]
