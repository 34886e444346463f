"""The inputs of ``smqtool plan`` (smqtool.planning.inputs) and its document and lines (smqtool.report)."""

from __future__ import annotations

from pathlib import Path

import pytest

from smqtool.errors import DesignError, TaskError
from smqtool.planning.inputs import load_plan_inputs
from smqtool.report.documents.plan import unflyable_document


def test_load_plan_inputs_names_the_files_read() -> None:
    p = load_plan_inputs("s3q-prototype", "rectangle-route")
    assert p.platform.name == "s3q-prototype" and p.route.name == "rectangle-route" and p.uncertainty is None
    assert list(p.files) == ["design", "route"]
    assert Path(str(p.files["design"])).name == "s3q-prototype.yaml" and p.files["route"] == p.route.source


def test_load_plan_inputs_with_an_uncertainty_set_names_it_as_given() -> None:
    p = load_plan_inputs("s3q-prototype", "rectangle-route", "s3q-payload-1kg")
    assert p.uncertainty is not None and p.files["uncertainty"] == "s3q-payload-1kg"


@pytest.mark.parametrize(
    ("design", "route", "error", "text"),
    [
        ("s2q-prototype", "rectangle-route", DesignError, "plan needs a rank-6 design"),
        ("no-such-design", "rectangle-route", DesignError, "no-such-design"),
        ("s3q-prototype", "no-such-route", TaskError, "no-such-route"),
    ],
)
def test_load_plan_inputs_refuses_before_any_work(design: str, route: str, error: type, text: str) -> None:
    with pytest.raises(error, match=text):
        load_plan_inputs(design, route)


def test_unflyable_document() -> None:
    assert unflyable_document("r", "d", "why") == {"route": "r", "design": "d", "status": "unflyable", "reason": "why"}
