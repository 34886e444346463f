"""``smqtool design optimize``: continuous optimisation of the parameters within their bounds.

Differential evolution under Deb's feasibility rules (:mod:`smqtool.studio.de`;
seeded, the whole population evaluated through the backend's map, so the
result does not depend on the number of workers) minimises one objective;
integer parameters are rounded. Each candidate gets a rank key
``(tier, violation, objective)``:

* tier 0: status ``ok`` and every constraint met (violation 0): ranked by the objective;
* tier 1: status ``ok``, some constraint failed: ranked by the total normalised
  violation (:meth:`~smqtool.studio.spec.Constraint.violation`), a graded
  measure, so a population without any feasible member still moves towards
  the feasible region;
* tier 2: a requirement failed (``cannot-hover``, ``underactuated``): ranked by
  how far the hover margin is below 0 (N), when it is known;
* tier 3: ``bad-geometry`` or ``failed``.

So any feasible candidate beats any infeasible one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from smqtool.errors import BudgetError, DesignError
from smqtool.parallel import Backend
from smqtool.studio.de import RankKey, deb_minimize
from smqtool.studio.evaluate import Candidate, CandidateResult, CandidateStatus, EvalSettings, evaluate
from smqtool.studio.family import candidate_doc
from smqtool.studio.spec import Parameter, SweepSpec
from smqtool.studio.sweep import settings_of

__all__ = ["OPTIMIZE_BUDGET", "GenerationRecord", "OptimizeOutcome", "optimize", "rank_key"]

#: Budget of :func:`optimize` (objective evaluations) when neither the call nor the sweep file gives one.
OPTIMIZE_BUDGET = 5000


@dataclass(frozen=True)
class GenerationRecord:
    """Best of the population after one generation (generation 0: the initial population).

    Attributes
    ----------
    generation, evaluations : int
        Generation, and distinct candidates evaluated so far.
    objective : float or None
        The best member's objective, in the metric's own sign and unit (None: not defined).
    violation : float
        Its constraint violation (0 when feasible; see :func:`rank_key`).
    best_params : dict of str to float
    feasible : bool
    """

    generation: int
    evaluations: int
    objective: float | None
    violation: float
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
    key: RankKey
    history: tuple[GenerationRecord, ...]
    generations: int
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


def rank_key(spec: SweepSpec, res: CandidateResult) -> tuple[RankKey, tuple[bool, ...]]:
    """The Deb rank key of an evaluated candidate (module docstring) and its constraint verdicts."""
    verdicts = tuple(c.holds(res.metrics.get(c.metric)) for c in spec.constraints)
    obj = spec.objectives[0]
    v = res.metrics.get(obj.metric)
    f = obj.sign * float(v) if v is not None and not isinstance(v, bool) and math.isfinite(float(v)) else math.inf
    if res.status is CandidateStatus.OK:
        gap = sum(c.violation(res.metrics.get(c.metric)) for c in spec.constraints)
        if gap == 0.0 and all(verdicts) and math.isfinite(f):
            return (0, 0.0, f), verdicts
        return (1, gap if gap > 0.0 else 1.0, f), verdicts
    if res.status in (CandidateStatus.CANNOT_HOVER, CandidateStatus.UNDERACTUATED):
        m = res.metrics.get("hover_margin")
        below = -float(m) if isinstance(m, float | int) and not isinstance(m, bool) and math.isfinite(m) else math.inf
        return (2, max(0.0, below), f), verdicts
    return (3, 1.0, f), verdicts


@dataclass
class _Evaluator:
    """The picklable evaluation sent to the workers, and a cache of distinct parameter vectors."""

    spec: SweepSpec
    settings: EvalSettings
    free: tuple[Parameter, ...]
    fixed: dict[str, float]
    cache: dict[tuple[float, ...], CandidateResult] = field(default_factory=dict)

    def params(self, x: np.ndarray) -> dict[str, float]:
        vals = {p.name: float(round(v)) if p.integer else float(v) for p, v in zip(self.free, x, strict=True)}
        return {p.name: vals.get(p.name, self.fixed.get(p.name, math.nan)) for p in self.spec.parameters}

    def candidate(self, x: tuple[float, ...]) -> Candidate:
        params = self.params(np.array(x))
        doc = candidate_doc(self.spec.base_doc, params, self.spec.frame_model, f"{self.spec.name}-optimum")
        return Candidate(0, params, doc)

    def __call__(self, x: tuple[float, ...]) -> CandidateResult:
        return evaluate(self.candidate(x), self.settings)

    def batch(self, backend: Backend, X: np.ndarray) -> list[RankKey]:
        xs = [tuple(float(v) for v in row) for row in X]
        new = list(dict.fromkeys(x for x in xs if x not in self.cache))
        light = _Evaluator(self.spec, self.settings, self.free, self.fixed)  # no cache to the workers
        for x, res in zip(new, backend.map(light, new), strict=True):
            self.cache[x] = res
        return [rank_key(self.spec, self.cache[x])[0] for x in xs]


def optimize(spec: SweepSpec, backend: Backend, budget: int | None = None) -> OptimizeOutcome:
    """Minimise the sweep's single objective over its bounded parameters (module docstring).

    ``budget``: the largest number of evaluations (default: the sweep file's ``budget``, else
    :data:`OPTIMIZE_BUDGET`).

    Raises
    ------
    DesignError
        Parameters without bounds, or not exactly one objective.
    BudgetError
        ``(maxiter + 1) * population`` evaluations would exceed ``budget``.
    """
    budget = budget if budget is not None else spec.budget or OPTIMIZE_BUDGET
    free, fixed = _variables(spec)
    opt = spec.optimizer
    d = len(free)
    pop = 2 ** math.ceil(math.log2(opt.popsize * d))  # a Sobol initial population is 2^k
    planned = pop * (opt.maxiter + 1)
    if planned > budget:
        raise BudgetError(
            "--budget",
            f"up to {planned} evaluations ((maxiter + 1) x a population of {pop}), more than the "
            f"budget of {budget}; raise it with --budget or lower optimizer.maxiter / popsize",
        )
    ev = _Evaluator(spec, settings_of(spec), tuple(free), fixed)
    backend.expect(planned)
    history: list[GenerationRecord] = []

    def record(x: np.ndarray, key: RankKey) -> None:
        obj = spec.objectives[0].sign * key[2] if math.isfinite(key[2]) else None
        feas = key[0] == 0
        history.append(GenerationRecord(len(history), len(ev.cache), obj, key[1], ev.params(x), feas))

    res = deb_minimize(
        lambda X: ev.batch(backend, X),
        bounds=[(p.low, p.high) for p in free],
        integer=[p.integer for p in free],
        population=pop,
        maxiter=opt.maxiter,
        tol=opt.tol,
        seed=opt.seed,
        callback=record,
    )
    x = tuple(float(v) for v in res.x)
    result = ev.cache[x]
    cand = ev.candidate(x)
    key, verdicts = rank_key(spec, result)
    return OptimizeOutcome(
        spec,
        cand.params,
        cand.doc,
        result,
        key[0] == 0,
        verdicts,
        key,
        tuple(history),
        res.generations,
        len(ev.cache),
        res.message,
    )
