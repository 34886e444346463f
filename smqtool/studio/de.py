"""Differential evolution with Deb's feasibility rules (the search engine of ``design optimize``).

Each evaluated point has a **rank key** ``(tier, violation, objective)``
compared lexicographically (Deb, 2000, "An efficient constraint handling
method for genetic algorithms"):

* a feasible point (tier 0, violation 0) beats every infeasible one;
* two infeasible points: the lower tier, then the smaller violation wins
  (a graded measure of how far the point is from feasibility, so the search
  is pulled towards the feasible region even when no point of the first
  population is feasible);
* two feasible points: the smaller objective wins.

The scheme is scipy's default ``best1bin``: the initial population is a
scrambled Sobol sample of ``2^k`` points (seeded), every generation builds one
trial per member, ``best + F (x_r0 - x_r1)`` with F drawn uniformly in
``[0.5, 1)`` per generation, binomial crossover with probability 0.7 (one
coordinate always from the mutant), coordinates outside the bounds redrawn
uniformly, integer coordinates rounded. The whole trial population is
evaluated at once (``evaluate_batch``: the backend's map, so the result does
not depend on the number of workers) and a trial replaces its target when its
key is not worse. The search stops after ``maxiter`` generations, or earlier
when every member is feasible and the objective's spread is small:
``std(f) <= tol * |mean(f)|`` (scipy's relative criterion, with ``atol = 0``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

__all__ = ["DEResult", "RankKey", "deb_minimize"]

#: ``(tier, violation, objective)``: tier 0 and violation 0 for a feasible point (module docstring).
RankKey = tuple[int, float, float]
FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DEResult:
    """Outcome of :func:`deb_minimize`.

    Attributes
    ----------
    x : ndarray, shape (d,)
        The best member (integer coordinates rounded).
    key : RankKey
        Its rank key.
    generations : int
        Generations after the initial population.
    converged : bool
        True when the tolerance criterion stopped the search (False: ``maxiter`` reached).
    message : str
    """

    x: FloatArray
    key: RankKey
    generations: int
    converged: bool
    message: str


def _round(x: FloatArray, integer: NDArray[np.bool_]) -> FloatArray:
    y = x.copy()
    y[..., integer] = np.round(y[..., integer])
    return y


def _converged(keys: Sequence[RankKey], tol: float) -> bool:
    if any(k[0] != 0 or k[1] != 0.0 for k in keys):
        return False
    f = np.array([k[2] for k in keys], dtype=float)
    if not np.all(np.isfinite(f)):
        return False
    return bool(np.std(f) <= tol * abs(float(np.mean(f))))


def _trials(pop: FloatArray, best: int, lo: FloatArray, hi: FloatArray, rng: np.random.Generator) -> FloatArray:
    n, d = pop.shape
    scale = rng.uniform(0.5, 1.0)
    trials = np.empty_like(pop)
    for i in range(n):
        others = [j for j in range(n) if j != i]
        if len(others) >= 2:
            r0, r1 = rng.choice(others, size=2, replace=False)
        else:  # a population of 1 or 2 (tiny test runs): the difference is 0 or the other member's
            r0, r1 = rng.choice(n, size=2, replace=True)
        mutant = pop[best] + scale * (pop[r0] - pop[r1])
        cross = np.asarray(rng.random(d) < 0.7, dtype=bool)
        cross[rng.integers(d)] = True
        t = np.where(cross, mutant, pop[i])
        out = (t < lo) | (t > hi)
        t[out] = lo[out] + rng.random(int(out.sum())) * (hi[out] - lo[out])
        trials[i] = t
    return trials


def deb_minimize(
    evaluate_batch: Callable[[FloatArray], list[RankKey]],
    bounds: Sequence[tuple[float, float]],
    integer: Sequence[bool],
    population: int,
    maxiter: int,
    tol: float,
    seed: int,
    callback: Callable[[FloatArray, RankKey], None] | None = None,
) -> DEResult:
    """Minimise under Deb's rules (module docstring).

    Parameters
    ----------
    evaluate_batch : callable
        ``evaluate_batch(X)`` for ``X`` of shape (m, d) returns the m rank keys, in order.
    bounds : sequence of (low, high), length d
    integer : sequence of bool, length d
        Which coordinates are integers (rounded before evaluation).
    population : int
        Members (a power of 2: the Sobol sample; at least 4 for the scheme to be DE's).
    maxiter : int
        Generations after the initial population.
    tol : float
        Relative tolerance of the stopping criterion.
    seed : int
    callback : callable, optional
        ``callback(best_x, best_key)`` after the initial population and after every generation.

    Returns
    -------
    DEResult
    """
    lo = np.array([b[0] for b in bounds], dtype=float)
    hi = np.array([b[1] for b in bounds], dtype=float)
    isint = np.array(integer, dtype=bool)
    rng = np.random.default_rng(seed)
    unit = qmc.Sobol(len(lo), scramble=True, seed=seed).random_base2(int(math.log2(population)))
    pop = _round(lo + unit * (hi - lo), isint)
    keys = list(evaluate_batch(pop))
    best = min(range(len(keys)), key=lambda i: (keys[i], i))
    if callback:
        callback(pop[best].copy(), keys[best])
    for gen in range(1, maxiter + 1):
        if _converged(keys, tol):
            return DEResult(pop[best].copy(), keys[best], gen - 1, True, "converged (relative spread <= tol)")
        trials = _round(_trials(pop, best, lo, hi, rng), isint)
        tkeys = evaluate_batch(trials)
        for i, k in enumerate(tkeys):
            if k <= keys[i]:
                pop[i], keys[i] = trials[i], k
        best = min(range(len(keys)), key=lambda i: (keys[i], i))
        if callback:
            callback(pop[best].copy(), keys[best])
    done = _converged(keys, tol)
    msg = "converged (relative spread <= tol)" if done else f"maximum number of generations ({maxiter}) reached"
    return DEResult(pop[best].copy(), keys[best], maxiter, done, msg)
