"""Campaign options and uncertainty files (issue 20) against the contract: exit 2 with one line naming them."""

from __future__ import annotations

import pytest

from tests.fuzz.cases import seeded
from tests.fuzz.cases_campaign import campaign_option_case, campaign_uncertainty_case
from tests.fuzz.session import FuzzSession, failure_message, generate

pytestmark = [pytest.mark.fuzz, pytest.mark.slow]

# (family, strategy, cases in the ci profile; x10 in the long profile)
FAMILIES = {
    "campaign-options": (seeded(campaign_option_case), 10),
    "campaign-uncertainty": (seeded(campaign_uncertainty_case), 10),
}


@pytest.mark.parametrize("family", list(FAMILIES))
def test_campaign_inputs_keep_the_contract(fuzz: FuzzSession, family: str) -> None:
    strategy, n = FAMILIES[family]
    cases = generate(strategy, n)
    failures = fuzz.run_all(cases)
    assert not failures, failure_message(failures, len(cases))
