"""Every command on every edge design of issue 22 (tests/fuzz/edge.py): an answer, never exit 3."""

from __future__ import annotations

from typing import Any

import pytest

from tests.fuzz.edge import EDGE
from tests.fuzz.session import FuzzSession

pytestmark = [pytest.mark.fuzz, pytest.mark.slow]


@pytest.mark.parametrize("case", EDGE, ids=[c["description"] for c in EDGE])
def test_edge_design_gets_an_answer_from_every_command(fuzz: FuzzSession, case: dict[str, Any]) -> None:
    viol = fuzz.run(case)
    fuzz.write_report()
    r = fuzz.results[-1]
    assert not viol, (
        "\n".join(f"{v.key()}: {v.detail}" for v in viol) + f"\nexit {r['exit_code']}, stderr: " + (r["stderr"][:400])
    )
