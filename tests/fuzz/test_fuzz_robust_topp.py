"""``certify-trajectory --uncertainty --time-optimal`` (issue 19, item 4) against the contract: a bad uncertainty
file exits 2 with one line naming it and the field; a valid one gives a verdict with no NaN in any JSON."""

from __future__ import annotations

import pytest
import yaml

from smqtool.robust.uncertainty_file import parse_uncertainty
from tests.fuzz.cases import seeded
from tests.fuzz.cases_robust_topp import UNCERTAINTY, robust_topp_case
from tests.fuzz.session import FuzzSession, failure_message, generate

pytestmark = [pytest.mark.fuzz, pytest.mark.slow]

# (family, strategy, cases in the ci profile; x10 in the long profile)
FAMILIES = {"robust-topp": (seeded(robust_topp_case), 3)}


def test_the_family_starts_from_a_valid_uncertainty_file() -> None:
    u = parse_uncertainty(yaml.safe_load(UNCERTAINTY), "u.yaml")
    assert u.payload_mass == (0.0, 0.3) and u.thrust_scale["*"] == (0.9, 1.0)


@pytest.mark.parametrize("family", list(FAMILIES))
def test_robust_time_optimal_inputs_keep_the_contract(fuzz: FuzzSession, family: str) -> None:
    strategy, n = FAMILIES[family]
    cases = generate(strategy, n)
    failures = fuzz.run_all(cases)
    assert not failures, failure_message(failures, len(cases))
