"""Summary statistics of a campaign: per-metric mean and percentiles, the success rate and its Wilson interval.

The success criterion is either the default -- the run completed (simulated its whole
duration) and no command was infeasible -- or a list of thresholds in the one grammar of
:func:`smqtool.registry.parse_threshold` (``position_max_m<=0.1``) on the run's metrics,
all of which must hold; a run that did not complete never succeeds, and a metric without a
finite value fails its threshold.

The success rate ``p = s / n`` comes with the Wilson score interval at 95 % (Wilson 1927;
Newcombe 1998, method 3), which stays inside [0, 1] and is sound for ``s`` near 0 or ``n``::

    centre = (p + z^2 / 2n) / (1 + z^2 / n),  half = z / (1 + z^2 / n) sqrt(p (1 - p) / n + z^2 / 4n^2)
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from smqtool.errors import ArgumentError
from smqtool.registry import Threshold, parse_threshold

__all__ = ["DEFAULT_SUCCESS", "Z95", "MetricStats", "SuccessCriterion", "metric_stats", "parse_success", "wilson"]

#: The two-sided 95 % normal quantile.
Z95 = 1.959963984540054
#: The default criterion, in words.
DEFAULT_SUCCESS = "completed and never infeasible"


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (module docstring).

    Parameters
    ----------
    successes, n : int
        ``0 <= successes <= n``, ``n >= 1``.
    z : float
        Normal quantile (default: 95 %, two-sided).

    Returns
    -------
    (float, float)
        Lower and upper bound, in [0, 1].

    Raises
    ------
    ArgumentError
        ``n < 1`` or ``successes`` outside [0, n].
    """
    if n < 1 or not 0 <= successes <= n:
        raise ArgumentError("successes", f"need 0 <= successes <= n and n >= 1, got {successes} of {n}")
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n))
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


@dataclass(frozen=True)
class SuccessCriterion:
    """When a run counts as a success (module docstring); no thresholds: the default."""

    thresholds: tuple[Threshold, ...] = ()

    @property
    def text(self) -> str:
        """The criterion in words."""
        if not self.thresholds:
            return DEFAULT_SUCCESS
        return "completed and " + " and ".join(str(t) for t in self.thresholds)

    def check(self, metrics: Sequence[str] | None) -> None:
        """Refuse a threshold on a metric the runs do not report (None: no run reported metrics).

        Raises
        ------
        ArgumentError
            (``--success``) naming the metric and the closest names.
        """
        if metrics is None:
            return
        for t in self.thresholds:
            if t.figure not in metrics:
                close = difflib.get_close_matches(t.figure, list(metrics), n=3, cutoff=0.6)
                hint = (
                    f"did you mean {' or '.join(close)}?" if close else f"a run reports {', '.join(metrics[:8])}, ..."
                )
                raise ArgumentError("--success", f"unknown metric {t.figure!r} ({hint})")

    def met(self, completed: bool, metrics: Mapping[str, object]) -> bool:
        """Whether a run with these flattened metrics succeeded."""
        if not completed:
            return False
        if not self.thresholds:
            return metrics.get("infeasible_steps") == 0
        for t in self.thresholds:
            v = metrics.get(t.figure)
            if isinstance(v, bool):
                v = float(v)
            if not isinstance(v, int | float) or not math.isfinite(v) or not t.met(float(v)):
                return False
        return True


def parse_success(exprs: Sequence[str] | None) -> SuccessCriterion:
    """Parse ``--success`` thresholds (each ``METRIC<op>VALUE``; all must hold).

    Raises
    ------
    ArgumentError
        (``--success``) a malformed threshold.
    """
    out = []
    for e in exprs or []:
        t = parse_threshold(e)
        if isinstance(t, str):
            raise ArgumentError("--success", t)
        out.append(t)
    return SuccessCriterion(tuple(out))


@dataclass(frozen=True)
class MetricStats:
    """Statistics of one metric over the runs where it has a finite value.

    ``n`` counts those runs; the figures are None when ``n`` is 0 (JSON null, never NaN).
    """

    n: int
    mean: float | None
    p50: float | None
    p95: float | None
    p99: float | None
    max: float | None
    min: float | None

    def to_dict(self) -> dict[str, float | int | None]:
        """``{"n", "mean", "p50", "p95", "p99", "max", "min"}``."""
        return {"n": self.n, "mean": self.mean, "p50": self.p50, "p95": self.p95, "p99": self.p99,
                "max": self.max, "min": self.min}  # fmt: skip


def metric_stats(values: Sequence[float | None]) -> MetricStats:
    """Mean, median, 95th and 99th percentiles (linear interpolation), max and min of the finite values."""
    x = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if x.size == 0:
        return MetricStats(0, None, None, None, None, None, None)
    q = np.percentile(x, [50.0, 95.0, 99.0])
    return MetricStats(int(x.size), float(x.mean()), float(q[0]), float(q[1]), float(q[2]), float(x.max()),
                       float(x.min()))  # fmt: skip
