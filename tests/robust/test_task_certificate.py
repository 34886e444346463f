"""``robust/certification.py``: the one composition behind ``certify-trajectory`` (certificate, time scale,
time-optimal retiming, robust results) and the checks of its retiming options."""

from types import SimpleNamespace

import pytest

from smqtool.errors import ArgumentError
from smqtool.io.loader import load_design
from smqtool.robust.certification import MIN_LIMIT, TaskCertificate, certify_task, check_sampling, retiming_limits
from smqtool.trajectory.certify import certify
from smqtool.trajectory.tasks.task import load_task


@pytest.mark.parametrize(
    "args, option",
    [
        ((1, 0.1, None, None), "--grid"),
        ((20_001, 0.1, None, None), "--grid"),
        ((200, 1.0, None, None), "--safety"),
        ((200, -0.1, None, None), "--safety"),
        ((200, 0.1, MIN_LIMIT / 2, None), "--max-speed"),
        ((200, 0.1, None, float("nan")), "--max-accel"),
    ],
)
def test_retiming_limits_names_the_option_out_of_range(args, option):
    with pytest.raises(ArgumentError) as exc:
        retiming_limits(*args)
    assert exc.value.name == option and str(exc.value).startswith(f"option {option}: must be in [")


def test_retiming_limits_keeps_the_values_given():
    r = retiming_limits(50, 0.2, 1.5, None)
    assert (r.grid, r.limits.safety, r.limits.max_speed, r.limits.max_accel) == (50, 0.2, 1.5, None)


def _result(**kw):
    fields = dict(certification=SimpleNamespace(certified=True), time_scaling=None, time_optimal=None, sets=None,
                  uncertainty=None, robust=None, robust_time_scale=None, robust_time_optimal=None)  # fmt: skip
    return TaskCertificate(**(fields | kw))


def test_the_verdict_is_the_most_specific_result_present():
    no, yes = SimpleNamespace(certified=False), SimpleNamespace(certified=True)
    assert _result().certified
    assert not _result(time_optimal=no).certified
    assert _result(time_optimal=no, robust=yes).certified
    assert not _result(time_optimal=yes, robust=yes, robust_time_optimal=no).certified


def test_certify_task_is_the_certificate_and_time_scale_of_the_library(tmp_path):
    platform = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    c = certify_task(platform, task, tmp_path, samples=40, time_scale=True)
    ref = certify(platform, task, samples=40)
    assert c.certification.certified == ref.certified and (c.certification.feasible == ref.feasible).all()
    assert c.time_scaling is not None and c.time_scaling.alpha > 0
    assert c.time_optimal is c.robust is c.sets is None
    assert list(tmp_path.iterdir()) == []  # only a retiming writes into the folder


@pytest.mark.parametrize(
    "samples, rate, option",
    [(10, 50.0, "--samples/--rate"), (None, 0.0, "--rate"), (None, float("inf"), "--rate"), (None, -1.0, "--rate")],
)
def test_check_sampling_names_the_option(samples, rate, option):
    with pytest.raises(ArgumentError) as exc:
        check_sampling(samples, rate)
    assert exc.value.name == option


def test_a_sampling_over_the_budget_is_named_by_the_option_that_set_it(tmp_path):
    platform = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    for samples, rate, option in ((10**9, None, "--samples"), (None, 1e9, "--rate")):
        with pytest.raises(ArgumentError) as exc:
            certify_task(platform, task, tmp_path, samples=samples, rate=rate)
        assert exc.value.name == option
