"""One deterministic case per failure group of issue 14 (see tests/fuzz/known.py)."""

from __future__ import annotations

from typing import Any

import pytest

from tests.fuzz.known import KNOWN
from tests.fuzz.session import FuzzSession

pytestmark = [pytest.mark.fuzz, pytest.mark.slow]


@pytest.mark.parametrize("case", KNOWN, ids=[c["description"] for c in KNOWN])
def test_known_hostile_case_keeps_the_contract(fuzz: FuzzSession, case: dict[str, Any]) -> None:
    viol = fuzz.run(case)
    fuzz.write_report()
    r = fuzz.results[-1]
    assert not viol, (
        "\n".join(f"{v.key()}: {v.detail}" for v in viol) + f"\nexit {r['exit_code']}, stderr: " + (r["stderr"][:400])
    )
