"""Mutated input files (designs, tasks, task CSVs, wrench CSVs, scenarios, gains, sweeps, uncertainty files)."""

from __future__ import annotations

import pytest

from tests.fuzz.cases import (
    csv_task_case,
    design_case,
    gains_case,
    scenario_case,
    seeded,
    sweep_case,
    task_case,
    uncertainty_case,
    wrench_csv_case,
)
from tests.fuzz.session import FuzzSession, failure_message, generate

pytestmark = [pytest.mark.fuzz, pytest.mark.slow]

# (family/command, strategy, cases in the ci profile; x10 in the long profile)
FAMILIES = {
    "design-allocate": (seeded(design_case, "allocate"), 260),
    "design-check-design": (seeded(design_case, "check-design"), 12),
    "design-feasible-set": (seeded(design_case, "feasible-set compute"), 12),
    "task-certify": (seeded(task_case), 270),
    "task-csv-certify": (seeded(csv_task_case), 160),
    "wrench-csv-plot": (seeded(wrench_csv_case), 25),
    "scenario-simulate": (seeded(scenario_case), 45),
    "gains-simulate": (seeded(gains_case), 15),
    "sweep-design-sweep": (seeded(sweep_case), 10),
    "uncertainty-check-design": (seeded(uncertainty_case), 30),
}


@pytest.mark.parametrize("family", list(FAMILIES))
def test_mutated_inputs_keep_the_contract(fuzz: FuzzSession, family: str) -> None:
    strategy, n = FAMILIES[family]
    cases = generate(strategy, n)
    failures = fuzz.run_all(cases)
    assert not failures, failure_message(failures, len(cases))
