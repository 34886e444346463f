"""``smqtool compare``: in-process (CliRunner) and one real subprocess."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.report.compare import Row, best_index

runner = CliRunner()


@pytest.fixture(scope="module")
def doc():
    r = runner.invoke(
        app, ["compare", "s3q-prototype", "s3q-tilted", "--task", "s3q-rectangle", "--json", "--directions", "64"]
    )
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def test_json_rows_have_stable_keys_and_best_marks(doc):
    assert doc["designs"] == ["s3q-prototype", "s3q-tilted"]
    rows = {r["key"]: r for r in doc["rows"]}
    for key in ("max_payload_kg", "max_torque_Nm.yaw", "hover_margin", "hover_margin_lower_bound",
                "sets.force.volume", "sets.moment.volume", "tasks.s3q-rectangle.certified",
                "tasks.s3q-rectangle.alpha", "tasks.s3q-rectangle.time_optimal_s"):  # fmt: skip
        assert key in rows, key
        assert set(rows[key]) == {"key", "label", "better", "values", "notes", "best"}
    yaw = rows["max_torque_Nm.yaw"]
    assert yaw["better"] == "larger"
    assert yaw["best"] == ["s3q-tilted"] and yaw["values"]["s3q-tilted"] > yaw["values"]["s3q-prototype"]
    assert rows["tasks.s3q-rectangle.alpha"]["better"] == "smaller"


def test_values_agree_with_check_design(doc):
    r = runner.invoke(app, ["check-design", "s3q-tilted", "--json"])
    cd = json.loads(r.stdout)
    rows = {r["key"]: r for r in doc["rows"]}
    assert rows["max_payload_kg"]["values"]["s3q-tilted"] == pytest.approx(cd["max_payload_kg"], rel=1e-12)
    assert rows["hover_margin"]["values"]["s3q-tilted"] == pytest.approx(cd["hover_margin"], rel=1e-12)


def test_best_index_ties_and_direction():
    r = Row("k", "k", "smaller", (2.0, 1.0, 1.0, None), ("", "", "", "n/a"))
    assert best_index(r) == [1, 2]
    assert best_index(Row("k", "k", "larger", (None, None), ("", ""))) == []


def test_out_writes_html_bars_and_sets(tmp_path):
    out = tmp_path / "cmp"
    r = runner.invoke(app, ["compare", "s2q-prototype", "s3q-prototype", "--out", str(out), "--directions", "32"])
    assert r.exit_code == 0, r.output
    html = (out / "compare.html").read_text()
    assert "<table>" in html and "sets.png" in html and "bar-max_payload_kg.png" in html
    assert (out / "sets.png").stat().st_size > 0 and (out / "bar-max_payload_kg.png").stat().st_size > 0
    assert json.loads((out / "compare.json").read_text())["designs"] == ["s2q-prototype", "s3q-prototype"]

    # every file written is listed (issue 22: it listed 3 and wrote 15)
    written = sorted(p.name for p in out.iterdir())
    line = " ".join(r.stdout.split())
    assert f"wrote {len(written)} files into" in line and all(name in line for name in written)
    r = runner.invoke(
        app, ["compare", "s2q-prototype", "s3q-prototype", "--out", str(out), "--directions", "32", "--json"]
    )
    outputs = json.loads(r.stdout)["outputs"]
    assert sorted(Path(f).name for f in outputs.values()) == written and outputs["bar max_payload_kg"]


@pytest.mark.parametrize(
    "args",
    [
        ["compare", "s3q-prototype"],
        ["compare", "s3q-prototype", "s3q-prototype"],
        ["compare", "s3q-prototype", "no-such-design"],
        ["compare", "s3q-prototype", "s3q-tilted", "--directions", "3"],
        ["compare", "s3q-prototype", "s3q-tilted", "--task", "no-such-task"],
    ],
)
def test_bad_input_exits_2_with_one_line(args):
    r = runner.invoke(app, args)
    assert r.exit_code == 2, r.output
    assert len(r.stderr.strip().splitlines()) == 1


def test_help_documents_every_option():
    r = runner.invoke(app, ["compare", "--help"])
    assert r.exit_code == 0
    for opt in ("--task", "--json", "--out", "--directions", "--grid"):
        assert opt in r.stdout


def test_real_subprocess_json():
    p = subprocess.run(
        [sys.executable, "-m", "smqtool", "compare", "s2q-prototype", "collinear-3q", "--json", "--directions", "32"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    rows = {r["key"]: r for r in d["rows"]}
    assert rows["rank"]["values"] == {"s2q-prototype": 5, "collinear-3q": 5}
    assert all(isinstance(v, int) for v in rows["rank"]["values"].values())


def test_compare_uncertainty_and_faults_rows_equal_check_design():
    r = runner.invoke(app, ["compare", "s3q-prototype", "s6q-hexagon", "--uncertainty", "s3q-payload-1kg",
                            "--faults", "1", "--directions", "16", "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    rows = {row["key"]: row for row in json.loads(r.stdout)["rows"]}
    for name in ("s3q-prototype", "s6q-hexagon"):
        cd = runner.invoke(app, ["check-design", name, "--uncertainty", "s3q-payload-1kg", "--faults", "1", "--json"])
        doc = json.loads(cd.stdout)
        # equal to 1e-12 relative, not bit for bit: two identical in-process computations were seen to differ
        # by 1e-14 in a full run (the cause was not found in smqtool's caches, see issue 23)
        for key in ("max_payload_kg", "hover_margin"):
            assert rows[f"robust.{key}"]["values"][name] == pytest.approx(doc["robust"][key], rel=1e-12)
        assert rows["fault_tolerant"]["values"][name] == doc["fault_tolerant"]
        worst = doc["faults_summary"]["worst"]["hover_margin"]["min"]
        assert rows["faults.hover_margin.min"]["values"][name] == worst
