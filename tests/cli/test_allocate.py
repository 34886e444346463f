"""``smqtool allocate`` through CliRunner and a real subprocess."""

import json
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.io import load_design

runner = CliRunner()

KEYS = {"design", "requested_solver", "feasible", "solver", "status", "iterations", "wrench", "cost_N2", "active"}


def _json(args):
    r = runner.invoke(app, ["allocate", *args, "--json"])
    return r.exit_code, (json.loads(r.stdout) if r.stdout.strip() else None), r


def test_hover_json_is_equal_share_and_exit_0():
    code, d, r = _json(["s3q-prototype", "--hover"])
    assert code == 0, r.output
    assert KEYS <= set(d) and d["feasible"] and d["solver"] == "dual"
    p = load_design("s3q-prototype").platform
    for q in d["quadrotors"]:
        np.testing.assert_allclose(q["Lambda_N"], [0, 0, p.mbar * p.gravity / 3], atol=1e-9)
        assert set(q) == {"name", "Lambda_N", "thrust_N", "thrust_use", "tilt_deg", "tilt_use"}
    np.testing.assert_allclose(d["wrench"]["force_N"], p.G()[:3])


@pytest.mark.parametrize("solver", ["socp", "barrier", "dual", "auto"])
def test_solvers_agree_on_a_wrench(solver):
    code, d, r = _json(["s3q-prototype", "--wrench", "6", "1", "-20", "0.5", "0.2", "0.1", "--solver", solver])
    assert code == 0, r.output
    code2, ref, _ = _json(["s3q-prototype", "--wrench", "6", "1", "-20", "0.5", "0.2", "0.1", "--solver", "socp"])
    L = np.array([q["Lambda_N"] for q in d["quadrotors"]])
    Lr = np.array([q["Lambda_N"] for q in ref["quadrotors"]])
    assert np.linalg.norm(L - Lr) <= 1e-5 * np.linalg.norm(Lr)


def test_closed_form_on_s2q_table_output():
    r = runner.invoke(app, ["allocate", "s2q-prototype", "--hover"])
    assert r.exit_code == 0, r.output
    assert "closed-form" in r.stdout and "FEASIBLE" in r.stdout and "q2" in r.stdout


def test_infeasible_wrench_exits_1_with_evidence():
    code, d, r = _json(["s3q-prototype", "--wrench", "0", "0", "-60", "0", "0", "0"])
    assert code == 1
    assert d["feasible"] is False and "infeasible" in d["status"] and d["cost_N2"] is None
    r = runner.invoke(app, ["allocate", "s3q-prototype", "--wrench", "0", "0", "-60", "0", "0", "0"])
    assert r.exit_code == 1 and "INFEASIBLE" in r.stdout


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["s3q-prototype"], "exactly one of"),
        (["s3q-prototype", "--hover", "--wrench", "0", "0", "0", "0", "0", "0"], "exactly one of"),
        (["s3q-prototype", "--hover", "--solver", "magic"], "--solver"),
        (["s3q-prototype", "--hover", "--solver", "closed-form"], "closed-form"),
        (["collinear-3q", "--hover", "--solver", "barrier"], "rank"),
        (["no-such-design", "--hover"], "no-such-design"),
        (["s3q-prototype", "--wrench", "nan", "0", "0", "0", "0", "0"], "--wrench"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, needle):
    r = runner.invoke(app, ["allocate", *args])
    assert r.exit_code == 2, r.output
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and "Traceback" not in r.output


def test_real_subprocess():
    out = subprocess.run(
        [sys.executable, "-m", "smqtool", "allocate", "s4q-square", "--hover", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["feasible"] is True
    bad = subprocess.run(
        [sys.executable, "-m", "smqtool", "allocate", "s4q-square", "--solver", "x", "--hover"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and bad.stdout == ""


def test_solver_choices_match_the_library():
    from smqtool.allocation import SOLVERS
    from smqtool.cli._common import SOLVER_CHOICES

    assert tuple(SOLVER_CHOICES) == tuple(SOLVERS)


def test_socp_on_a_1e308_wrench_says_infeasible_with_the_bound():
    """Issue 22 item 4: exit 1 (infeasible by size), not 3, and the wrench printed without overflow."""
    r = runner.invoke(app, ["allocate", "s3q-prototype", "--solver", "socp", "--wrench", *["1e308"] * 6])
    assert r.exit_code == 1, r.output
    out = " ".join(r.stdout.split())
    assert "exceeds the total thrust" in out and "u_f = [1e+308, 1e+308, 1e+308] N" in out
    code, d, r = _json(["s3q-prototype", "--solver", "socp", "--wrench", *["1e308"] * 6])
    assert code == 1 and d["status"].startswith("infeasible") and not d["feasible"], r.output
