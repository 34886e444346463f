"""The studio's campaign metric: ``campaign.<scenario>.success_rate`` with a ``campaign`` section in the sweep file."""

from __future__ import annotations

from pathlib import Path

import pytest

from smqtool.campaign import parse_success, run_campaign
from smqtool.campaign.setup import build_campaign
from smqtool.errors import DesignError
from smqtool.parallel import open_backend
from smqtool.studio.spec import read_spec
from smqtool.studio.sweep import run_sweep

CAMPAIGN = 'campaign: {runs: 4, task: s3q-hover, duration: 1.0, success: ["position_max_m<=0.1"]}\n'
SWEEP = """\
name: campaign-sweep
base: s3q-prototype
frame_model: {hub_mass_kg: 0.15, arm_mass_kg_per_m: 0.35}
parameters:
  polygon.n: {values: [3]}
  polygon.circumradius_m: {values: [0.45, 0.6]}
uncertainty: UNC
CAMPAIGN
objectives:
  - maximize: campaign.s3q-hover-lab.success_rate
best: 2
"""


def _sweep(tmp_path: Path, unc: Path, campaign: str = CAMPAIGN, old: str = "", new: str = "") -> Path:
    f = tmp_path / "s.yaml"
    text = SWEEP.replace("UNC", str(unc)).replace("CAMPAIGN\n", campaign)
    f.write_text(text.replace(old, new) if old else text, encoding="utf-8")
    return f


def test_sweep_rate_is_the_campaign_commands_rate_on_the_written_design(tmp_path: Path, uncertainty_file: Path) -> None:
    with open_backend(0) as b:
        outcome = run_sweep(read_spec(_sweep(tmp_path, uncertainty_file)), tmp_path / "out", b)
    rates = {r.index: r.metrics["campaign.s3q-hover-lab.success_rate"] for r in outcome.rows}
    assert len(outcome.best) == 2 and all(isinstance(v, float) and 0.0 <= v <= 1.0 for v in rates.values())
    for idx, path in outcome.best:
        c = build_campaign(str(path), "s3q-hover", "s3q-hover-lab", runs=4, uncertainty=str(uncertainty_file),
                           duration=1.0)  # fmt: skip
        with open_backend(0) as b:
            res = run_campaign(c, tmp_path / f"camp{idx}", b, parse_success(["position_max_m<=0.1"]))
        assert res.summary.success_rate == rates[idx]
    assert 0.0 < sum(rates.values()) < 2.0  # neither all-fail nor all-succeed: the criterion discriminates


@pytest.mark.parametrize(
    ("campaign", "old", "new", "field", "problem"),
    [
        ("", "", "", "objectives[0].maximize", "needs a 'campaign: {runs: N, task: TASK}' section"),
        (CAMPAIGN, "s3q-hover-lab.success_rate", "no-such-scenario.success_rate", "objectives[0].maximize",
         "no-such-scenario"),
        (CAMPAIGN, "runs: 4", "runs: 0", "campaign.runs", "must be an integer in [1, 100,000]"),
        (CAMPAIGN, "task: s3q-hover", "task: no-task", "campaign.task", "unknown task 'no-task'"),
        (CAMPAIGN, "position_max_m<=0.1", "position_max_m=<0.1", "campaign.success", "is not FIGURE<op>VALUE"),
        (CAMPAIGN, "duration: 1.0", "plant: jet", "campaign.plant", "must be one of rigid, quadrotors, mujoco"),
    ],
)  # fmt: skip
def test_bad_campaign_entries_name_the_field(tmp_path: Path, uncertainty_file: Path, campaign: str, old: str,
                                              new: str, field: str, problem: str) -> None:  # fmt: skip
    with pytest.raises(DesignError) as exc:
        read_spec(_sweep(tmp_path, uncertainty_file, campaign, old, new))
    assert f": {field}: " in str(exc.value) and problem in str(exc.value), str(exc.value)
