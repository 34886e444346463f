"""Every command's options and arguments with hostile values, against the contract."""

from __future__ import annotations

from typing import Any

import pytest
import typer.main

from smqtool.cli import app
from tests.fuzz.cases import seeded
from tests.fuzz.cases_campaign import CAMPAIGN
from tests.fuzz.cases_plan import PLAN
from tests.fuzz.options import COMMANDS, option_case
from tests.fuzz.session import FuzzSession, failure_message, generate

pytestmark = [pytest.mark.fuzz, pytest.mark.slow]

# cases per command in the ci profile (x10 in the long profile)
N_CASES = {"check-design": 12, "feasible-set compute": 30, "feasible-set plot": 30, "allocate": 70,
           "certify-trajectory": 70, "simulate": 40, "run": 8, "compare": 6, "export mjcf": 20, "design sweep": 6,
           "design optimize": 4}  # fmt: skip


def _cli_options() -> dict[str, set[str]]:
    """Option names (and <argument> names) of every leaf command of the real CLI."""
    root = typer.main.get_command(app)
    out: dict[str, set[str]] = {}

    def walk(cmd: Any, prefix: str) -> None:
        if hasattr(cmd, "commands"):  # a group (typer may use its own copy of click: no isinstance)
            for name, sub in cmd.commands.items():
                walk(sub, f"{prefix} {name}".strip())
            return
        names = set()
        for p in cmd.params:
            if type(p).__name__.endswith("Argument"):
                names.add(f"<{p.name}>")
            else:
                names.update(o for o in p.opts if o.startswith("--") and o != "--help")
        out[prefix] = names

    walk(root, "")
    return out


def test_every_cli_option_is_fuzzed() -> None:
    cli = _cli_options()
    table: dict[str, set[str]] = {}
    # the campaign options of simulate and the plan command are fuzzed by their own families
    # (tests/fuzz/test_fuzz_campaign.py, test_fuzz_plan.py) from these tables
    for c in (*COMMANDS, CAMPAIGN, PLAN):
        table.setdefault(c.name, set()).update(o.name for o in c.opts)
    missing = {cmd: sorted(opts - table.get(cmd, set())) for cmd, opts in cli.items()}
    missing = {k: v for k, v in missing.items() if v}
    assert not missing, f"options with no fuzz entry in tests/fuzz/options.py: {missing}"


@pytest.mark.parametrize("command", [c.name for c in COMMANDS])
def test_hostile_options_keep_the_contract(fuzz: FuzzSession, command: str) -> None:
    cmd = next(c for c in COMMANDS if c.name == command)
    cases = generate(seeded(option_case, cmd), N_CASES[command])
    failures = fuzz.run_all(cases)
    assert not failures, failure_message(failures, len(cases))
