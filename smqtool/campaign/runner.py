"""Run a campaign on the Dask backend (:mod:`smqtool.parallel`), with the conventions of ``design sweep``.

Runs are sent to the backend in chunks (a few per worker and round). A worker keeps the
campaign it was sent first (:data:`_LOCAL`, by fingerprint), so the design's cached figures
and the compiled kernels are built once per process, not per run. Every finished run is
appended to ``results.csv`` at once (one ``write`` per row: an interrupted campaign keeps
complete rows), a rerun into the same folder keeps the rows of the same campaign (same
``key``) and simulates the others, and at the end the table is rewritten in run order: the
final table does not depend on the backend, the worker count or interruptions.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smqtool.campaign.aggregate import summarise
from smqtool.campaign.draws import draw_run, parameter_names
from smqtool.campaign.result import CampaignResult, RunRow
from smqtool.campaign.spec import CampaignSpec
from smqtool.campaign.summary import SuccessCriterion
from smqtool.campaign.table import FIXED, STATUS_COLUMNS, cell, flat_metrics, parse_cell, read_rows
from smqtool.errors import ArgumentError, SolverError
from smqtool.io.sweep_table import append_row, write_table
from smqtool.parallel import Backend

__all__ = ["RunOutput", "run_campaign", "run_chunk", "run_one", "success_count"]

Progress = Callable[[int, int], None]
#: The campaign a worker process holds (fingerprint -> spec; one at a time).
_LOCAL: dict[str, CampaignSpec] = {}
#: Runs per task sent to a worker, at most.
MAX_CHUNK = 25


@dataclass(frozen=True)
class RunOutput:
    """What a worker sends back for one run: the row's values and the run's CPU time [s] (not in the table).

    ``cpu_s`` is the CPU time of the thread that ran the simulation, inside ``simulate`` only.
    """

    run: int
    seed: int
    params: dict[str, Any]
    status: str
    outcome: str
    reason: str
    stopped_at_s: float | None
    metrics: dict[str, Any]
    cpu_s: float


def run_one(spec: CampaignSpec, k: int) -> RunOutput:
    """Draw and simulate run ``k`` (a run the numerics could not decide is a row of status ``undecided``)."""
    from smqtool.simulation.loop.runner import simulate

    d = draw_run(spec, k)
    t0 = time.thread_time()  # this thread only: a Dask worker's own threads (heartbeats, ...) are overhead
    try:
        res = simulate(spec.platform, spec.task, d.scenario, plant=spec.plant, solver=spec.solver)
    except SolverError as exc:
        return RunOutput(k, d.seed, d.params, "undecided", "undecided", str(exc), None, {}, time.thread_time() - t0)
    cpu = time.thread_time() - t0
    doc = res.metrics.to_dict()
    return RunOutput(
        k, d.seed, d.params, doc["status"], doc["outcome"], doc.get("reason", ""), doc.get("stopped_at_s"),
        flat_metrics(doc), cpu,
    )  # fmt: skip


def success_count(spec: CampaignSpec, criterion: SuccessCriterion | None = None) -> int:
    """Fly every run of ``spec`` in this process, in memory (no files), and count the successes.

    The studio's ``campaign.<scenario>.success_rate`` (each candidate is one task on the backend already).
    Each run is the run of the same index of :func:`run_campaign`; ``criterion`` is checked against the
    first run's metric names.
    """
    criterion = criterion or SuccessCriterion()
    n = 0
    for k in range(spec.runs):
        o = run_one(spec, k)
        if k == 0 and o.metrics:
            criterion.check(list(o.metrics))
        n += criterion.met(o.status == "completed", o.metrics)
    return n


def run_chunk(runs: list[int], spec: CampaignSpec, key: str) -> list[RunOutput]:
    """Simulate ``runs`` with the worker's copy of the campaign ``key`` (module docstring)."""
    held = _LOCAL.get(key)
    if held is None:
        _LOCAL.clear()
        _LOCAL[key] = held = spec
    return [run_one(held, k) for k in runs]


def _cells(key: str, names: list[str], criterion: SuccessCriterion, o: RunOutput, metric_names: list[str]) -> list[str]:
    ok = criterion.met(o.status == "completed", o.metrics)
    return [
        str(o.run), str(o.seed), key, *(cell(o.params.get(n)) for n in names),
        o.status, o.outcome, cell(ok), o.reason, cell(o.stopped_at_s),
        *(cell(o.metrics.get(m)) for m in metric_names),
    ]  # fmt: skip


def row_from_cells(header: list[str], cells: list[str], n_params: int, criterion: SuccessCriterion) -> RunRow:
    """A :class:`RunRow` from a table row (the success re-evaluated with ``criterion``)."""
    p0 = len(FIXED)
    m0 = p0 + n_params + len(STATUS_COLUMNS)
    params = {h: parse_cell(c) for h, c in zip(header[p0 : p0 + n_params], cells[p0 : p0 + n_params], strict=True)}
    metrics = {h: parse_cell(c) for h, c in zip(header[m0:], cells[m0:], strict=True)}
    status, outcome, _, reason, stopped = cells[p0 + n_params : m0]
    ok = criterion.met(status == "completed", metrics)
    cells = list(cells)
    cells[p0 + n_params + 2] = cell(ok)
    at = parse_cell(stopped)
    return RunRow(
        run=int(cells[0]), seed=int(cells[1]), params=params, status=status, outcome=outcome, reason=reason,
        stopped_at_s=float(at) if at is not None else None, success=ok, metrics=metrics, cells=tuple(cells),
    )  # fmt: skip


def _new_header(prefix: list[str], o: RunOutput, head: list[str] | None, path: Path) -> list[str]:
    """The table's columns from the first run with metrics; refused when ``path`` holds other columns."""
    header = prefix + list(o.metrics)
    if head is not None and head != header:
        raise ArgumentError(
            "--out", f"{path} holds results with other columns (another campaign?); use a new --out folder"
        )
    return header


def _chunks(todo: list[int], workers: int, chunk: int | None) -> list[list[int]]:
    size = chunk or max(1, min(MAX_CHUNK, math.ceil(len(todo) / (8 * max(1, workers)))))
    return [todo[i : i + size] for i in range(0, len(todo), size)]


def run_campaign(
    spec: CampaignSpec,
    out: Path,
    backend: Backend,
    criterion: SuccessCriterion | None = None,
    progress: Progress | None = None,
    chunk: int | None = None,
) -> CampaignResult:
    """Simulate every run of the campaign into ``out/results.csv``; resumes what is there.

    Parameters
    ----------
    spec : CampaignSpec
    out : Path
        Output folder (created).
    backend : Backend
    criterion : SuccessCriterion, optional
        Default: completed and never infeasible.
    progress : callable, optional
        ``progress(done, total)`` at the start and after every finished chunk.
    chunk : int, optional
        Runs per task sent to a worker (default: a few per worker and round, at most :data:`MAX_CHUNK`).

    Raises
    ------
    ArgumentError
        ``out`` holds the table of another campaign (other columns).
    KeyboardInterrupt
        Passed on; the rows finished so far are in ``results.csv``.
    """
    criterion = criterion or SuccessCriterion()
    key = spec.fingerprint()
    names = parameter_names(spec)
    prefix = [*FIXED, *names, *STATUS_COLUMNS]
    path = out / "results.csv"
    head, kept = read_rows(path, prefix, key, spec.runs)
    header = head if kept else None
    todo = [k for k in range(spec.runs) if k not in kept]
    resumed = len(kept)
    if progress:
        progress(len(kept), spec.runs)
    cpu = 0.0
    pending: list[RunOutput] = []  # undecided runs before the first run with metrics (which sets the columns)

    def keep(o: RunOutput, header: list[str]) -> None:
        cells = _cells(key, names, criterion, o, header[len(prefix) :])
        append_row(path, header, cells)
        kept[o.run] = cells

    fn = functools.partial(run_chunk, spec=spec, key=key)
    for outputs in backend.imap_unordered(fn, _chunks(todo, backend.workers, chunk)):
        for o in outputs:
            cpu += o.cpu_s
            if header is None and not o.metrics:
                pending.append(o)
                continue
            if header is None:
                header = _new_header(prefix, o, head, path)
                criterion.check(header[len(prefix) :])
            for p in [*pending, o]:
                keep(p, header)
            pending.clear()
        if progress:
            progress(len(kept), spec.runs)
    if header is None:  # every run undecided
        header = prefix
        for p in pending:
            keep(p, header)
    criterion.check(header[len(prefix) :] or None)
    rows = [row_from_cells(header, kept[k], len(names), criterion) for k in range(spec.runs)]
    write_table(path, header, [list(r.cells) for r in rows])
    return CampaignResult(
        rows=tuple(rows),
        summary=summarise(rows, criterion),
        evaluated=len(todo),
        resumed=resumed,
        run_cpu_s=cpu,
        parameter_names=tuple(names),
        files={"results": path},
    )
