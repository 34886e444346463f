"""``--help`` summaries read whole (issue 22): none cut mid-phrase ("(paper Fig.", "(Eq.") or with "...".

Checked at 80 columns for the sub-command listings of the groups owned by the CLI modules
(``feasible-set``, ``export``).
"""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()


def _listing(args: list[str]) -> list[str]:
    r = runner.invoke(app, args, env={"COLUMNS": "80"}, terminal_width=80)
    assert r.exit_code == 0, r.output
    lines = r.stdout.split("Commands:")[1].strip().splitlines()
    return [ln.strip() for ln in lines if ln.strip()]


@pytest.mark.parametrize("group", ["feasible-set", "export"])
def test_subcommand_summaries_are_whole_sentences(group):
    rows = _listing([group, "--help"])
    assert rows
    for row in rows:
        name, summary = row.split(None, 1)
        assert not summary.endswith("..."), row
        assert summary.endswith(".") and not summary.endswith(("Fig.", "Eq.", "e.g.")), row
        assert summary.count("(") == summary.count(")"), row


#: Top-level commands whose summaries the CLI modules own (``design`` is the studio's).
OWN = ("allocate", "certify-trajectory", "check-design", "compare", "simulate", "run", "export", "feasible-set")


def test_top_level_summaries_are_whole_sentences():
    rows = dict(row.split(None, 1) for row in _listing(["--help"]) if row.split()[0] in OWN)
    assert set(rows) == set(OWN)
    for name, summary in rows.items():
        assert not summary.endswith("...") and summary.endswith("."), (name, summary)
        assert not summary.endswith(("Fig.", "Eq.", "e.g.")) and summary.count("(") == summary.count(")"), name
