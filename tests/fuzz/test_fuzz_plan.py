"""Route files and options of ``smqtool plan`` (issue 21) against the contract: exit 2 with one line naming them."""

from __future__ import annotations

import pytest

from tests.fuzz.cases import seeded
from tests.fuzz.cases_plan import plan_option_case, plan_route_case, valid_route
from tests.fuzz.session import FuzzSession, failure_message, generate

pytestmark = [pytest.mark.fuzz, pytest.mark.slow]

# (family, strategy, cases in the ci profile; x10 in the long profile)
FAMILIES = {"plan-route": (seeded(plan_route_case), 6), "plan-options": (seeded(plan_option_case), 6)}


def test_the_unmutated_route_is_valid(tmp_path) -> None:
    from smqtool.planning.route_file import parse_route

    spec = parse_route(valid_route(), "r.yaml")
    assert len(spec.points) == 3 and len(spec.corridor) == 2


@pytest.mark.parametrize("family", list(FAMILIES))
def test_plan_inputs_keep_the_contract(fuzz: FuzzSession, family: str) -> None:
    strategy, n = FAMILIES[family]
    cases = generate(strategy, n)
    failures = fuzz.run_all(cases)
    assert not failures, failure_message(failures, len(cases))
