"""Scenario faults, payload and thrust scale (issue 20) against the contract: bad entries exit 2 with one line
naming the file and the field; valid variants give a verdict with no NaN in any JSON."""

from __future__ import annotations

import pytest
import yaml

from smqtool.simulation.scenario.reader import parse_scenario
from tests.fuzz.cases import seeded
from tests.fuzz.cases_faults import BAD_ENTRIES, SCENARIO, fault_entry_case, fault_scenario_case
from tests.fuzz.session import FuzzSession, failure_message, generate

pytestmark = [pytest.mark.fuzz, pytest.mark.slow]

# (family, strategy, cases in the ci profile; x10 in the long profile)
FAMILIES = {
    "fault-entries": (seeded(fault_entry_case), 10),
    "fault-scenario": (seeded(fault_scenario_case), 4),
}


def test_the_family_starts_from_a_valid_scenario() -> None:
    sc = parse_scenario(yaml.safe_load(SCENARIO), "faults.yaml")
    assert len(sc.faults) == 3 and sc.payload is not None and sc.thrust_scale == 0.97
    assert len({label for label, *_ in BAD_ENTRIES}) == len(BAD_ENTRIES)


@pytest.mark.parametrize("family", list(FAMILIES))
def test_fault_inputs_keep_the_contract(fuzz: FuzzSession, family: str) -> None:
    strategy, n = FAMILIES[family]
    cases = generate(strategy, n)
    failures = fuzz.run_all(cases)
    assert not failures, failure_message(failures, len(cases))
