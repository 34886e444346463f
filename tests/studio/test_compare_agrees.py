"""compare and design sweep give the same value for every figure they share (issue 23, item 1).

Both call one design-metrics path (``smqtool.studio.design_metrics`` for the set volumes and the task
results, ``assess_design`` for the check-design figures). On every bundled design a one-candidate
sweep whose only parameter keeps the design as it is, against ``compare`` of that design.
"""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.io import bundled_designs, load_design
from smqtool.io.sweep_table import read_table

runner = CliRunner()

SHARED = ("mass_kg", "max_payload_kg", "max_lateral_force_N.min_over_directions", "max_torque_Nm.yaw", "hover_margin",
          "sets.force.volume", "sets.moment.volume")  # fmt: skip


def _tasks_for(name: str) -> list[str]:
    """s3q-rectangle for the rank-6 designs (compare flies every task on both of its designs)."""
    return ["s3q-rectangle"] if load_design(name).platform.actuation.rank == 6 else []


@pytest.mark.parametrize("name", bundled_designs())
def test_compare_and_sweep_agree_on_every_shared_figure(name, tmp_path):
    tasks = _tasks_for(name)
    keys = (*SHARED, *(f"tasks.{t}.{q}" for t in tasks for q in ("certified", "alpha", "time_optimal_s")))
    mass = load_design(name).platform.frame.mass
    sweep = tmp_path / "s.yaml"
    metrics = "\n".join(f"  - {m}" for m in keys)
    sweep.write_text(
        f"name: same\nbase: {name}\nrequire: []\nparameters:\n  design.frame.mass: {{values: [{mass!r}]}}\n"
        f"metrics:\n{metrics}\n"
    )
    r = runner.invoke(app, ["design", "sweep", str(sweep), "--out", str(tmp_path / "o"), "--workers", "0"])
    assert r.exit_code in (0, 1), r.output
    head, rows = read_table(tmp_path / "o" / "results.csv")
    row = dict(zip(head, rows[0], strict=True))
    other = "s3q-prototype" if name != "s3q-prototype" else "s3q-tilted"
    c = runner.invoke(app, ["compare", name, other, *(a for t in tasks for a in ("--task", t)), "--json"])
    assert c.exit_code == 0, c.output
    values = {r["key"]: r["values"][load_design(name).platform.name] for r in json.loads(c.stdout)["rows"]}
    for key in keys:
        got, want = row[key], values[key]
        if isinstance(want, bool):
            assert got == ("true" if want else "false"), key
        elif want is None or want == "inf":
            assert got in ("", "inf"), (key, got, want)
        else:
            assert float(got) == pytest.approx(want, rel=1e-12), key
