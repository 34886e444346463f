"""Candidate parameter sets of a sweep: the grid of listed values times the random or Sobol samples of bounded ones.

Parameters given as ``values`` or ``range`` form a Cartesian grid (the first
parameter varies slowest); parameters given as ``bounds`` are sampled
together, ``sampling.samples`` points, uniformly at random or by a scrambled
Sobol sequence (:class:`scipy.stats.qmc.Sobol`), both seeded by
``sampling.seed``. Every grid point is combined with every sample. Integer
parameters sample the integers ``low..high`` evenly.
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
from scipy.stats import qmc

from smqtool.errors import BudgetError, DesignError
from smqtool.studio.spec import Parameter, SweepSpec

__all__ = ["candidate_count", "candidate_params", "scale_unit"]


def scale_unit(p: Parameter, u: float) -> float:
    """Map u in [0, 1) to the parameter's bounds (integers: ``low..high`` in equal parts)."""
    if p.integer:
        k = math.floor(u * (p.high - p.low + 1))
        return float(min(p.high, p.low + k))
    return float(p.low + u * (p.high - p.low))


def _unit_samples(method: str, d: int, n: int, seed: int) -> np.ndarray:
    if method == "random":
        return np.random.default_rng(seed).random((n, d))
    eng = qmc.Sobol(d, scramble=True, seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "balance properties" warning for n not a power of 2
        return eng.random(n)


def candidate_count(spec: SweepSpec) -> int:
    """How many candidates the sweep generates (without generating them)."""
    grid = math.prod(len(p.values) for p in spec.parameters if p.kind != "bounds")
    sampled = any(p.kind == "bounds" for p in spec.parameters)
    return grid * (spec.sampling["samples"] if sampled and spec.sampling else 1)


def candidate_params(spec: SweepSpec, budget: int) -> list[dict[str, float]]:
    """Every candidate's parameter values, in candidate order.

    Parameters
    ----------
    spec : SweepSpec
    budget : int
        Largest number of candidates allowed.

    Raises
    ------
    DesignError
        A bounded parameter without ``sampling``, or ``sampling`` without one.
    BudgetError
        More candidates than ``budget``.
    """
    gridded = [p for p in spec.parameters if p.kind != "bounds"]
    bounded = [p for p in spec.parameters if p.kind == "bounds"]
    if bounded and spec.sampling is None:
        raise DesignError(spec.source, bounded[0].field, "bounds need a sampling: {method, samples} entry to sweep")
    if spec.sampling is not None and not bounded:
        raise DesignError(spec.source, "sampling", "no parameter has bounds to sample")
    n = candidate_count(spec)
    if n > budget:
        raise BudgetError(
            "--budget",
            f"the sweep has {n} candidates, more than the budget of {budget}; raise it with --budget "
            "or the file's budget, or sweep fewer values",
        )
    samples: list[list[float]] = [[]]
    if bounded and spec.sampling is not None:
        s = spec.sampling
        U = _unit_samples(s["method"], len(bounded), s["samples"], s["seed"])
        samples = [[scale_unit(p, float(u)) for p, u in zip(bounded, row, strict=True)] for row in U]
    order = [p.name for p in spec.parameters]
    out: list[dict[str, float]] = []
    for combo in itertools.product(*(p.values for p in gridded)):
        for srow in samples:
            values = dict(zip([p.name for p in gridded], combo, strict=True))
            values |= dict(zip([p.name for p in bounded], srow, strict=True))
            out.append({k: float(values[k]) for k in order})
    return out
