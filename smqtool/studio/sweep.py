"""``smqtool design sweep``: evaluate every candidate, keep the table, find the Pareto front, write the best.

Rows are appended to ``results.csv`` as candidates finish (so an interrupted
sweep keeps them); a rerun into the same folder keeps the rows whose key
(parameters plus every setting that decides the row) matches and evaluates
only the rest. At the end ``results.csv`` is rewritten in candidate order, so
the final table does not depend on the backend or on interruptions.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from smqtool.errors import ArgumentError, DesignError
from smqtool.io.design_writer import write_design
from smqtool.io.sweep_table import append_row, read_table, write_table
from smqtool.parallel import Backend
from smqtool.studio.evaluate import Candidate, EvalSettings, evaluate_many
from smqtool.studio.family import candidate_doc
from smqtool.studio.pareto import front_order, pareto_mask
from smqtool.studio.sampling import candidate_params
from smqtool.studio.spec import SweepSpec
from smqtool.studio.sweep_file import DEFAULT_BUDGET
from smqtool.studio.table import SweepRow, candidate_key, header, objective_vector, result_cells, row_from_cells

__all__ = [
    "DERIVED",
    "Shortfall",
    "SweepOutcome",
    "discard_derived",
    "interrupted",
    "kept_rows",
    "plan",
    "run_sweep",
    "settings_of",
    "shortfall",
]

#: Outputs derived from the whole table, written once every row is done (removed when a run is interrupted).
DERIVED = ("pareto.csv", "best", "report.html")

Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class SweepOutcome:
    """Everything a sweep produced.

    Attributes
    ----------
    spec : SweepSpec
    rows : tuple of SweepRow
        One per candidate, in candidate order.
    pareto : tuple of int
        Candidate indices on the Pareto front, best first (lexicographic in the objectives).
    best : tuple of (int, Path)
        Candidates written as design files, and where.
    evaluated, resumed : int
        Candidates evaluated by this run, and rows kept from an earlier run.
    files : dict of str to Path
    """

    spec: SweepSpec
    rows: tuple[SweepRow, ...]
    pareto: tuple[int, ...]
    best: tuple[tuple[int, Path], ...]
    evaluated: int
    resumed: int
    files: dict[str, Path]


def settings_of(spec: SweepSpec) -> EvalSettings:
    """The evaluation settings of a sweep."""
    return EvalSettings(spec.metrics, spec.require, spec.tasks, spec.task_options, spec.uncertainty, spec.campaign)


def plan(spec: SweepSpec, budget: int | None = None) -> list[Candidate]:
    """Every candidate of the sweep (budget: explicit, else the file's, else the default)."""
    limit = budget if budget is not None else spec.budget if spec.budget is not None else DEFAULT_BUDGET
    return [
        Candidate(i, p, candidate_doc(spec.base_doc, p, spec.frame_model, f"{spec.name}-c{i}"))
        for i, p in enumerate(candidate_params(spec, limit))
    ]


def _resume(spec: SweepSpec, path: Path, keys: dict[int, str]) -> dict[int, list[str]]:
    if not path.exists():
        return {}
    head, rows = read_table(path)
    if head != header(spec):
        raise ArgumentError(
            "--out", f"{path} holds results with other columns (another sweep?); use a new --out folder"
        )
    kept: dict[int, list[str]] = {}
    for r in rows:
        try:
            idx = int(r[0])
        except ValueError:
            continue
        if keys.get(idx) == r[1]:
            kept[idx] = r
    return kept


def _chunks(cands: list[Candidate], workers: int, chunk: int | None) -> list[list[Candidate]]:
    size = chunk or max(1, min(8, math.ceil(len(cands) / (8 * max(1, workers)))))
    return [cands[i : i + size] for i in range(0, len(cands), size)]


def pareto_order(spec: SweepSpec, rows: list[SweepRow]) -> list[int]:
    """Indices of the Pareto-optimal feasible rows, best first (no objectives: every feasible row, by index).

    Objectives equal within :data:`~smqtool.studio.pareto.RTOL` tie; full ties are ordered by candidate index.
    """
    feas: list[tuple[SweepRow, list[float]]] = []
    for r in rows:
        f = objective_vector(spec, r) if r.feasible else None
        if f is not None:
            feas.append((r, f))
    if not feas:
        return []
    F = np.array([f for _, f in feas], dtype=float).reshape(len(feas), len(spec.objectives))
    mask = pareto_mask(F) if spec.objectives else np.ones(len(feas), dtype=bool)
    return front_order(F[mask], [r.index for (r, _), keep in zip(feas, mask, strict=True) if keep])


@dataclass(frozen=True)
class Shortfall:
    """Why no candidate meets the constraints.

    Attributes
    ----------
    statuses : tuple of (str, int)
        Candidates per status other than ``ok`` (they meet no constraint).
    failed : tuple of (str, int)
        Per constraint (its text): how many ``ok`` candidates fail it.
    closest : int or None
        The ``ok`` candidate with the smallest total normalised violation
        (:meth:`~smqtool.studio.spec.Constraint.violation`; lowest index on a tie); None without ``ok`` rows.
    closest_violation : float
    """

    statuses: tuple[tuple[str, int], ...]
    failed: tuple[tuple[str, int], ...]
    closest: int | None
    closest_violation: float


def shortfall(spec: SweepSpec, rows: list[SweepRow] | tuple[SweepRow, ...]) -> Shortfall:
    """Which constraints the candidates fail, and which candidate comes closest (see :class:`Shortfall`)."""
    statuses: dict[str, int] = {}
    ok = [r for r in rows if r.status == "ok"]
    for r in rows:
        if r.status != "ok":
            statuses[r.status] = statuses.get(r.status, 0) + 1
    failed = tuple((c.text, sum(not r.verdicts[k] for r in ok)) for k, c in enumerate(spec.constraints))
    best: tuple[float, int] | None = None
    for r in ok:
        v = sum(c.violation(r.metrics.get(c.metric)) for c in spec.constraints)
        if best is None or v < best[0]:
            best = (v, r.index)
    return Shortfall(
        tuple(sorted(statuses.items())),
        failed,
        None if best is None else best[1],
        math.nan if best is None else best[0],
    )


def kept_rows(spec: SweepSpec, out: Path, budget: int | None = None) -> tuple[int, int]:
    """Rows of ``out/results.csv`` that a rerun keeps, and the sweep's number of candidates."""
    cands = plan(spec, budget)
    fp = spec.fingerprint()
    keys = {c.index: candidate_key(spec, fp, c.params) for c in cands}
    try:
        kept = _resume(spec, out / "results.csv", keys)
    except (ArgumentError, DesignError):
        kept = {}
    return len(kept), len(cands)


def interrupted(spec: SweepSpec, out: Path, budget: int | None = None) -> tuple[list[str], int, int]:
    """After an interruption: remove the derived outputs from ``out`` (:func:`discard_derived`), count the rows kept.

    Returns
    -------
    tuple
        ``(removed, kept, total)``: the derived outputs removed, the rows of ``out/results.csv`` a rerun keeps
        (:func:`kept_rows`) and the sweep's number of candidates.
    """
    gone = discard_derived(out)
    return (gone, *kept_rows(spec, out, budget))


def discard_derived(out: Path) -> list[str]:
    """Remove the derived outputs (:data:`DERIVED`) from ``out``; returns the names that were there."""
    gone = []
    for name in DERIVED:
        p = out / name
        if p.is_dir():
            for f in p.glob("*.yaml"):
                f.unlink(missing_ok=True)
            try:
                p.rmdir()
            except OSError:
                pass  # other files in best/: leave the folder
            gone.append(name + "/")
        elif p.exists():
            p.unlink(missing_ok=True)
            gone.append(name)
    return gone


def _write_best(
    spec: SweepSpec, out: Path, cands: dict[int, Candidate], rows: dict[int, SweepRow], order: list[int]
) -> list[tuple[int, Path]]:
    folder = out / "best"
    if folder.is_dir():
        for old in folder.glob("*.yaml"):
            old.unlink()
    written = []
    for rank, idx in enumerate(order[: spec.best], start=1):
        r = rows[idx]
        params = ", ".join(f"{k} = {v:g}" for k, v in r.params.items())
        objs = ", ".join(f"{o.metric} = {r.metrics.get(o.metric)}" for o in spec.objectives)
        head = (
            f"Candidate {idx} of design sweep {spec.name} ({spec.source}), Pareto rank {rank}\n"
            f"base design {spec.base}; {params}\n{objs}"
        )
        path = folder / f"{rank:02d}-{spec.name}-c{idx}.yaml"
        write_design(path, cands[idx].doc, head)
        written.append((idx, path))
    return written


def run_sweep(
    spec: SweepSpec,
    out: Path,
    backend: Backend,
    budget: int | None = None,
    progress: Progress | None = None,
    chunk: int | None = None,
) -> SweepOutcome:
    """Evaluate the sweep into ``out`` (results.csv, pareto.csv, best/*.yaml); resumes what is there.

    Parameters
    ----------
    spec : SweepSpec
    out : Path
        Output folder (created).
    backend : Backend
    budget : int, optional
        Overrides the file's candidate budget.
    progress : callable, optional
        ``progress(done, total)`` after every finished candidate (and once at the start).
    chunk : int, optional
        Candidates per task sent to a worker (default: a few per worker and round).

    Raises
    ------
    BudgetError
        More candidates than the budget.
    ArgumentError
        ``out`` holds a results table with other columns.
    KeyboardInterrupt
        Passed on; the rows finished so far are in ``results.csv``.
    """
    cands = plan(spec, budget)
    fp = spec.fingerprint()
    keys = {c.index: candidate_key(spec, fp, c.params) for c in cands}
    results_path = out / "results.csv"
    head = header(spec)
    kept = _resume(spec, results_path, keys)
    resumed = len(kept)
    todo = [c for c in cands if c.index not in kept]
    if progress:
        progress(len(kept), len(cands))
    fn = functools.partial(evaluate_many, settings=settings_of(spec))
    params = {c.index: c.params for c in cands}
    for results in backend.imap_unordered(fn, _chunks(todo, backend.workers, chunk)):
        for res in results:
            cells = result_cells(spec, keys[res.index], params[res.index], res)
            append_row(results_path, head, cells)
            kept[res.index] = cells
            if progress:
                progress(len(kept), len(cands))
    rows = [row_from_cells(spec, kept[c.index]) for c in cands]
    write_table(results_path, head, [list(r.cells) for r in rows])
    order = pareto_order(spec, rows)
    by_index = {r.index: r for r in rows}
    pareto_path = write_table(out / "pareto.csv", head, [list(by_index[i].cells) for i in order])
    best = _write_best(spec, out, {c.index: c for c in cands}, by_index, order)
    return SweepOutcome(
        spec=spec,
        rows=tuple(rows),
        pareto=tuple(order),
        best=tuple(best),
        evaluated=len(todo),
        resumed=resumed,
        files={"results": results_path, "pareto": pareto_path},
    )
