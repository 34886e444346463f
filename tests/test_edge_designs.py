"""Every command on every edge design (tests/edge_designs.py) answers: issue 22, item 6.

On each edge design, ``check-design --json``, ``feasible-set compute``, ``certify-trajectory DESIGN
s3q-rectangle --time-scale`` (at most 20 s of CPU), ``simulate`` (0.2 s) and ``design sweep`` with the
design as the base of a one-candidate sweep give a verdict (exit 0 or 1) or a documented refusal
(exit 2 with one ``error:`` line naming the file), never "could not decide" (exit 3), never a
traceback. In-process through typer's CliRunner, and ``check-design`` also as a real subprocess.
"""

from __future__ import annotations

import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from tests.edge_designs import EDGE_DESIGNS, write_edge_designs

runner = CliRunner()

#: CPU budget of certify-trajectory --time-scale on an edge design [s] (issue 22, acceptance).
TIME_SCALE_CPU_S = 20.0

SWEEP = """name: edge-sweep
description: the edge design as the only candidate
base: {base}
parameters:
  design.gravity: {{values: [{gravity}]}}
metrics: [hover_margin]
constraints:
  - max_payload_kg >= 0
best: 1
"""


@pytest.fixture(scope="module")
def designs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    return write_edge_designs(tmp_path_factory.mktemp("edge"))


def _answers(argv: list[str], design: Path, also: tuple[str, ...] = ()) -> tuple[int, str, float]:
    """Run ``smqtool ARGV`` in-process; assert the contract; return (exit, stdout, CPU seconds)."""
    t0 = time.process_time()
    r = runner.invoke(app, argv, catch_exceptions=True)
    cpu = time.process_time() - t0
    shown = f"smqtool {' '.join(argv)} -> exit {r.exit_code}\nstdout: {r.stdout[-600:]}\nstderr: {r.stderr[-600:]}"
    assert r.exception is None or isinstance(r.exception, SystemExit), shown + f"\n{r.exception!r}"
    assert "Traceback" not in r.stdout + r.stderr, shown
    assert r.exit_code in (0, 1, 2), shown
    if r.exit_code == 2:  # a documented refusal: one line naming the design file (or the task)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error:"), shown
        assert any(name in lines[0] for name in (design.name, *also)), shown
    return r.exit_code, r.stdout, cpu


@pytest.mark.parametrize("key", list(EDGE_DESIGNS))
def test_check_design_answers(designs, key):
    code, out, _ = _answers(["check-design", str(designs[key]), "--json"], designs[key])
    if code in (0, 1):
        doc = json.loads(out, parse_constant=lambda c: pytest.fail(f"{c} in check-design --json"))
        # the sign of the hover margin agrees with hover.feasible (issue 22, item 1)
        margin = doc["hover_margin"]
        assert margin is None or (margin >= 0) == doc["hover"]["feasible"], doc["hover"]


def _figures(doc: dict) -> dict[str, float | None]:
    out: dict[str, float | None] = {"max_payload_kg": doc["max_payload_kg"], "hover_margin": doc["hover_margin"]}
    for group in ("max_lateral_force_N", "max_torque_Nm"):
        for k, v in doc[group].items():
            if k != "min_heading_deg":
                out[f"{group}.{k}"] = v
    return out


@pytest.mark.parametrize(("key", "force", "length"), [("gravity-1000g", 1e3, 1.0), ("kilometre", 1.0, 1e3)])
def test_scaled_edge_designs_have_the_prototypes_figures_scaled(designs, key, force, length):
    """1000 g with 1000 x the thrust: forces and torques x 1000, payload the same; 1 km: torques x 1000."""
    ref = _figures(json.loads(runner.invoke(app, ["check-design", "s3q-prototype", "--json"]).stdout))
    code, out, _ = _answers(["check-design", str(designs[key]), "--json"], designs[key])
    assert code == 0
    got = _figures(json.loads(out))
    for name, v in ref.items():
        scale = 1.0 if name == "max_payload_kg" else force * (length if name.startswith("max_torque") else 1.0)
        if name == "hover_margin":  # in (u_f, u_tau / L) units: forces
            scale = force
        assert v is not None and got[name] is not None, name
        assert got[name] == pytest.approx(v * scale, rel=1e-6, abs=1e-9 * force * length), name


def test_payload_at_the_edges_is_the_lift_left(designs):
    """Lift 0.99 x weight: 1 % of the mass too much (payload -0.0231 kg, or null with a reason); lift = weight: 0."""
    docs = {}
    for key in ("cannot-hover-1pc", "hover-edge"):
        code, out, _ = _answers(["check-design", str(designs[key]), "--json"], designs[key])
        docs[key] = json.loads(out)
    short = docs["cannot-hover-1pc"]
    assert short["hover"]["feasible"] is False
    if short["max_payload_kg"] is not None:
        assert short["max_payload_kg"] == pytest.approx(-0.01 * short["mass_kg"], rel=1e-6)
    edge = docs["hover-edge"]
    assert abs(edge["max_payload_kg"]) <= 1e-6 * edge["mass_kg"]


@pytest.mark.parametrize("key", list(EDGE_DESIGNS))
def test_feasible_set_compute_answers(designs, key):
    _answers(["feasible-set", "compute", str(designs[key]), "--json"], designs[key])


@pytest.mark.parametrize("key", list(EDGE_DESIGNS))
def test_certify_time_scale_answers_within_the_cpu_budget(designs, key, tmp_path):
    argv = ["certify-trajectory", str(designs[key]), "s3q-rectangle", "--time-scale", "--json", "--out", str(tmp_path)]
    code, out, cpu = _answers(argv, designs[key], also=("s3q-rectangle",))
    assert cpu <= TIME_SCALE_CPU_S, f"{key}: {cpu:.1f} s CPU"
    if code in (0, 1):
        ts = json.loads(out)["time_scale"]
        assert ts["status"] in ("scaled", "static", "impossible"), ts
        # alpha: a finite number, or the string "inf" for impossible (no Infinity in JSON)
        assert (ts["alpha"] == "inf") == (ts["status"] == "impossible"), ts
        assert ts["alpha"] == "inf" or math.isfinite(ts["alpha"]), ts
        if key in ("cannot-hover-1pc", "hover-edge"):  # infeasible at rest / at the limit while moving
            assert code == 1 and ts["status"] == "impossible" and "no time scale can help" in ts["reason"], ts


@pytest.mark.parametrize("key", list(EDGE_DESIGNS))
def test_certify_time_optimal_answers(designs, key, tmp_path):
    argv = ["certify-trajectory", str(designs[key]), "s3q-rectangle", "--time-optimal", "--grid", "60", "--json"]
    _answers([*argv, "--out", str(tmp_path)], designs[key], also=("s3q-rectangle",))


@pytest.mark.parametrize("key", list(EDGE_DESIGNS))
def test_simulate_answers(designs, key, tmp_path):
    argv = ["simulate", str(designs[key]), "s3q-hover", "--duration", "0.2", "--no-sets", "--out", str(tmp_path / "o")]
    code, _, _ = _answers(argv, designs[key], also=("s3q-hover",))
    if key == "cannot-hover-1pc":
        assert code == 1  # refused before any work: cannot hover at level attitude (issue 22, item 2)


@pytest.mark.parametrize("key", list(EDGE_DESIGNS))
def test_design_sweep_with_the_edge_design_as_its_candidate_answers(designs, key, tmp_path):
    gravity = 9810.0 if key == "gravity-1000g" else 9.81
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(SWEEP.format(base=designs[key], gravity=gravity), encoding="utf-8")
    code, _, _ = _answers(["design", "sweep", str(sweep), "--workers", "0", "--out", str(tmp_path / "o")], sweep)
    if code in (0, 1):
        rows = (tmp_path / "o" / "results.csv").read_text(encoding="utf-8").splitlines()
        assert len(rows) == 2 and ",failed," not in rows[1], rows


@pytest.mark.parametrize("key", ["hover-edge", "tiny-circle-50"])
def test_check_design_answers_as_a_real_process(designs, key):
    t0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(
        [sys.executable, "-m", "smqtool", "check-design", str(designs[key]), "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    t1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (t1.ru_utime + t1.ru_stime) - (t0.ru_utime + t0.ru_stime)
    assert r.returncode in (0, 1), f"exit {r.returncode} ({cpu:.1f} s CPU): {r.stderr[-600:]}"
    assert "Traceback" not in r.stderr
    json.loads(r.stdout, parse_constant=lambda c: pytest.fail(f"{c} in check-design --json"))


def test_time_scale_at_the_hover_edge_as_a_real_process_within_the_cpu_budget(designs, tmp_path):
    """The issue's case: 4 min 33 s of CPU and exit 3 before; a verdict (exit 1, impossible) within 20 s of CPU."""
    argv = ["certify-trajectory", str(designs["hover-edge"]), "s3q-rectangle", "--time-scale", "--json"]
    t0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(
        [sys.executable, "-m", "smqtool", *argv, "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    t1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (t1.ru_utime + t1.ru_stime) - (t0.ru_utime + t0.ru_stime)
    assert r.returncode == 1, f"exit {r.returncode} ({cpu:.1f} s CPU): {r.stderr[-600:]}"
    assert cpu <= TIME_SCALE_CPU_S, f"{cpu:.1f} s CPU"
    ts = json.loads(r.stdout)["time_scale"]
    assert ts["status"] == "impossible" and "at the limit" in ts["reason"]
