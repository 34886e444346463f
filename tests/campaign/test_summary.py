"""The Wilson interval against published values, the success criterion and the per-metric statistics."""

from __future__ import annotations

import math

import pytest

from smqtool.campaign.summary import SuccessCriterion, metric_stats, parse_success, wilson
from smqtool.errors import ArgumentError


@pytest.mark.parametrize(
    ("successes", "n", "low", "high"),
    [
        # Newcombe (1998), Statistics in Medicine 17:857-872, Table I, method 3 (Wilson score, no continuity correction)
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ],
)
def test_wilson_matches_newcombe_table(successes: int, n: int, low: float, high: float) -> None:
    lo, hi = wilson(successes, n)
    assert lo == pytest.approx(low, abs=5e-5)
    assert hi == pytest.approx(high, abs=5e-5)


def test_wilson_all_successes_reaches_one_and_refuses_nonsense() -> None:
    lo, hi = wilson(20, 20)
    assert hi == 1.0 and lo == pytest.approx(1.0 - 0.1611, abs=5e-5)
    with pytest.raises(ArgumentError):
        wilson(3, 2)
    with pytest.raises(ArgumentError):
        wilson(0, 0)


def test_success_criterion_default_and_thresholds() -> None:
    default = SuccessCriterion()
    assert default.met(True, {"infeasible_steps": 0})
    assert not default.met(True, {"infeasible_steps": 3})
    assert not default.met(False, {"infeasible_steps": 0})
    c = parse_success(["position_max_m<=0.1", "attitude_max_deg<5"])
    assert c.met(True, {"position_max_m": 0.1, "attitude_max_deg": 4.9})
    assert not c.met(True, {"position_max_m": 0.1000001, "attitude_max_deg": 4.9})
    assert not c.met(True, {"position_max_m": None, "attitude_max_deg": 4.9})  # no value: fails
    assert not c.met(True, {"position_max_m": math.nan, "attitude_max_deg": 4.9})
    assert not c.met(False, {"position_max_m": 0.0, "attitude_max_deg": 0.0})  # not completed: never a success
    assert c.text == "completed and position_max_m<=0.1 and attitude_max_deg<5"


def test_success_refuses_malformed_and_unknown_metric() -> None:
    with pytest.raises(ArgumentError, match="--success"):
        parse_success(["position_max_m=<0.1"])
    c = parse_success(["position_maxm<=0.1"])
    with pytest.raises(ArgumentError, match="did you mean position_max_m"):
        c.check(["position_max_m", "position_rms_m"])


def test_metric_stats_skip_missing_values_and_never_nan() -> None:
    s = metric_stats([1.0, 2.0, None, math.nan, 3.0, 4.0])
    assert s.n == 4 and s.mean == 2.5 and s.max == 4.0 and s.min == 1.0
    assert s.p50 == 2.5 and s.p95 == pytest.approx(3.85) and s.p99 == pytest.approx(3.97)
    empty = metric_stats([None, math.nan])
    assert empty.n == 0 and all(v is None for k, v in empty.to_dict().items() if k != "n")
