"""``smqtool design optimize``: continuous optimisation of the parameters within their bounds.

:func:`scipy.optimize.differential_evolution` (seeded, ``updating='deferred'``,
its population evaluated through the backend's map, so the result does not
depend on the number of workers) minimises one objective; integer parameters
use DE's ``integrality``. Constraints enter as a penalty: a candidate that
fails a requirement or a constraint scores ``PENALTY`` plus its total
normalised violation (:meth:`~smqtool.studio.spec.Constraint.violation`), so
any feasible candidate beats any infeasible one and infeasible ones are
still ranked by how far they are from feasibility.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import OptimizeResult, differential_evolution

from smqtool.errors import ArgumentError, BudgetError, DesignError
from smqtool.studio.backend import Backend
from smqtool.studio.evaluate import Candidate, CandidateResult, CandidateStatus, EvalSettings, evaluate
from smqtool.studio.family import candidate_doc
from smqtool.studio.spec import Parameter, SweepSpec
from smqtool.studio.sweep import settings_of

__all__ = ["PENALTY", "GenerationRecord", "OptimizeOutcome", "optimize"]

#: Score offset of an infeasible candidate.
PENALTY = 1.0e6


@dataclass(frozen=True)
class GenerationRecord:
    """Best of the population after one generation."""

    generation: int
    evaluations: int
    best_score: float
    best_params: dict[str, float]
    feasible: bool


@dataclass(frozen=True)
class OptimizeOutcome:
    """Result of :func:`optimize`: the optimum's parameters, document and metrics, and the history."""

    spec: SweepSpec
    params: dict[str, float]
    doc: dict[str, Any]
    result: CandidateResult
    feasible: bool
    verdicts: tuple[bool, ...]
    score: float
    history: tuple[GenerationRecord, ...]
    evaluations: int
    message: str


def _variables(spec: SweepSpec) -> tuple[list[Parameter], dict[str, float]]:
    free, fixed = [], {}
    for p in spec.parameters:
        if p.kind == "bounds":
            free.append(p)
        elif len(p.values) == 1:
            fixed[p.name] = p.values[0]
        else:
            raise DesignError(spec.source, p.field, "optimize needs bounds: [low, high] (or a single fixed value)")
    if not free:
        raise DesignError(spec.source, "parameters", "optimize needs at least one parameter with bounds")
    if len(spec.objectives) != 1:
        n = len(spec.objectives)
        raise DesignError(spec.source, "objectives", f"optimize needs exactly one objective, got {n}")
    return free, fixed


@dataclass(frozen=True)
class _Score:
    """The picklable objective sent to the workers: x -> penalised score."""

    spec: SweepSpec
    settings: EvalSettings
    free: tuple[Parameter, ...]
    fixed: dict[str, float]

    def params(self, x: np.ndarray) -> dict[str, float]:
        vals = {p.name: float(round(v)) if p.integer else float(v) for p, v in zip(self.free, x, strict=True)}
        return {p.name: vals.get(p.name, self.fixed.get(p.name, math.nan)) for p in self.spec.parameters}

    def run(self, x: np.ndarray) -> tuple[dict[str, float], dict[str, Any], CandidateResult, float, tuple[bool, ...]]:
        params = self.params(x)
        doc = candidate_doc(self.spec.base_doc, params, self.spec.frame_model, f"{self.spec.name}-optimum")
        res = evaluate(Candidate(0, params, doc), self.settings)
        verdicts = tuple(c.holds(res.metrics.get(c.metric)) for c in self.spec.constraints)
        obj = self.spec.objectives[0]
        v = res.metrics.get(obj.metric)
        ok = res.status is CandidateStatus.OK and all(verdicts) and v is not None and math.isfinite(float(v))
        if ok:
            score = obj.sign * float(v)  # type: ignore[arg-type]
        else:
            gap = sum(c.violation(res.metrics.get(c.metric)) for c in self.spec.constraints)
            score = PENALTY + (1.0 if res.status is not CandidateStatus.OK else 0.0) * PENALTY / 10 + gap
        return params, doc, res, score, verdicts

    def __call__(self, x: np.ndarray) -> float:
        return self.run(x)[3]


def optimize(spec: SweepSpec, backend: Backend, budget: int) -> OptimizeOutcome:
    """Minimise the sweep's single objective over its bounded parameters (module docstring).

    Raises
    ------
    DesignError
        Parameters without bounds, or not exactly one objective.
    BudgetError
        ``(maxiter + 1) * population`` evaluations would exceed ``budget``.
    """
    free, fixed = _variables(spec)
    opt = spec.optimizer
    d = len(free)
    pop = 2 ** math.ceil(math.log2(opt["popsize"] * d))  # a Sobol initial population is rounded up to 2^k
    planned = pop * (opt["maxiter"] + 1)
    if planned > budget:
        raise BudgetError(
            "--budget",
            f"up to {planned} evaluations ((maxiter + 1) x a population of {pop}), more than the "
            f"budget of {budget}; raise it with --budget or lower optimizer.maxiter / popsize",
        )
    score = _Score(spec, settings_of(spec), tuple(free), fixed)
    counter = [0]
    history: list[GenerationRecord] = []

    def mapper(fn: Any, xs: Any) -> list[float]:
        xs = list(xs)
        counter[0] += len(xs)
        return backend.map(fn, xs)

    def record(intermediate_result: OptimizeResult) -> None:
        f = float(intermediate_result.fun)
        history.append(
            GenerationRecord(len(history) + 1, counter[0], f, score.params(intermediate_result.x), f < PENALTY)
        )

    try:
        res = differential_evolution(
            score,
            bounds=[(p.low, p.high) for p in free],
            seed=opt["seed"],
            maxiter=opt["maxiter"],
            popsize=opt["popsize"],
            tol=opt["tol"],
            polish=False,
            init="sobol",
            updating="deferred",
            workers=mapper,
            integrality=[p.integer for p in free],
            callback=record,
        )
    except ValueError as exc:
        raise ArgumentError("optimizer", str(exc)) from None
    params, doc, result, best, verdicts = score.run(res.x)
    feasible = result.status is CandidateStatus.OK and all(verdicts) and best < PENALTY
    return OptimizeOutcome(
        spec, params, doc, result, feasible, verdicts, best, tuple(history), counter[0], str(res.message)
    )
