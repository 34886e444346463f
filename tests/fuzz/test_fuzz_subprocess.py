"""A sample of hostile cases through real processes (``python -m smqtool``), and Ctrl-C.

In-process runs cannot see what a real process prints outside click (warnings,
tracebacks of the interpreter, output of a signal), so a few representative cases of
every group run as subprocesses too; two are interrupted with SIGINT mid-run and must
exit 130 with one line and leave no partial output.
"""

from __future__ import annotations

import pytest

from tests.fuzz.cases import DESIGNS, SCENARIOS, TASKS, finish, text_of, text_spec
from tests.fuzz.contract import check
from tests.fuzz.driver import run_subprocess_case
from tests.fuzz.session import PROFILE, TIME_BUDGET, FuzzSession

pytestmark = [pytest.mark.fuzz, pytest.mark.slow]

S3Q = text_of(DESIGNS / "s3q-prototype.yaml")
RECT = text_of(TASKS / "s3q-rectangle.yaml")
LAB = text_of(SCENARIOS / "s3q-hover-lab.yaml")


def _case(name: str, argv: list[str], files: dict[str, str] | None = None, names: list[str] | None = None,
          chmod: dict[str, int] | None = None, dirs: dict[str, int] | None = None, **kw: object) -> dict:  # fmt: skip
    c = {
        "family": "subprocess", "command": argv[0] if argv[0] != "feasible-set" else "feasible-set " + argv[1],
        "description": name, "argv": argv, "files": {k: text_spec(v) for k, v in (files or {}).items()},
        "chmod": chmod or {}, "dirs": dirs or {}, "expect_names": names or [], "expect_fields": [], **kw,
    }  # fmt: skip
    return finish(c)


CASES = [
    _case("valid: certify the bundled rectangle", ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--json"]),
    _case(
        "design frame.mass := 10**400",
        ["allocate", "{tmp}/d.yaml", "--hover", "--json"],
        {"d.yaml": S3Q.replace("mass: 0.51", "mass: 1" + "0" * 400)},
        ["d.yaml"],
    ),  # fmt: skip
    _case(
        "design q1 position 1e200 (finite, huge)",
        ["allocate", "{tmp}/d.yaml", "--hover"],
        {"d.yaml": S3Q.replace("[0.577350269, 0.0, 0.0]", "[1.0e+200, 0.0, 0.0]")},
        ["d.yaml"],
    ),  # fmt: skip
    _case(
        "click usage error: --samples abc",
        ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--samples", "abc"],
        names=["--samples"],
    ),  # fmt: skip
    _case(
        "--out is a read-only folder",
        ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--out", "{tmp}/ro"],
        dirs={"ro": 0o755},
        chmod={"ro": 0o555},
        names=["--out", "ro"],
    ),  # fmt: skip
    _case(
        "unreadable design file",
        ["allocate", "{tmp}/d.yaml", "--hover"],
        {"d.yaml": S3Q},
        ["d.yaml"],
        chmod={"d.yaml": 0},
    ),  # fmt: skip
    _case(
        "scenario disturbance.force_std := 1e300",
        [
            "simulate",
            "s3q-prototype",
            "s3q-hover",
            "--scenario",
            "{tmp}/sc.yaml",
            "--duration",
            "0.1",
            "--no-sets",
            "--out",
            "{tmp}/out",
            "--json",
        ],
        {"sc.yaml": LAB.replace("force_std: 0.3", "force_std: 1.0e+300")},
        ["sc.yaml"],
    ),  # fmt: skip
    _case(
        "Ctrl-C during simulate",
        [
            "simulate",
            "s3q-prototype",
            "s3q-rectangle",
            "--scenario",
            "s3q-rectangle-lab",
            "--plant",
            "mujoco",
            "--duration",
            "300",
            "--out",
            "{tmp}/out",
        ],
        # 300 s of the MuJoCo plant (about 5 s at 65x real time, more on a cold cache): the signal lands
        # mid-run, not in the interpreter's teardown (where Python has reset SIGINT to its default action)
        interrupt=True,
        sigint_after=3.5,
    ),  # fmt: skip
    _case(
        "task laps := 1e9",
        ["certify-trajectory", "s3q-prototype", "{tmp}/t.yaml", "--json"],
        {"t.yaml": RECT.replace("laps: 1", "laps: 1000000000")},
        ["t.yaml"],
    ),  # fmt: skip
    _case(
        "deeply nested design value",
        ["allocate", "{tmp}/d.yaml", "--hover"],
        {"d.yaml": S3Q.replace("gravity: 9.81", "gravity: " + "[" * 5000 + "]" * 5000)},
        ["d.yaml"],
    ),  # fmt: skip
    _case(
        "design key with a newline",
        ["check-design", "{tmp}/d.yaml"],
        {"d.yaml": S3Q + '"bad\\nkey": 1\n'},
        ["d.yaml"],
        newline_input=True,
    ),  # fmt: skip
    _case(
        "Ctrl-C during feasible-set compute --out",
        ["feasible-set", "compute", "s3q-prototype", "--directions", "400000", "--out", "{tmp}/out"],
        interrupt=True,
        sigint_after=3.5,
    ),  # fmt: skip
]
CI_CASES = 8  # the first 8 in the ci profile, all in the long profile


@pytest.mark.parametrize("case", CASES[:CI_CASES] if PROFILE == "ci" else CASES, ids=lambda c: c["description"])
def test_subprocess_case_keeps_the_contract(fuzz: FuzzSession, case: dict) -> None:
    res = run_subprocess_case(case, fuzz.base, 3 * TIME_BUDGET, sigint_after=case.get("sigint_after"))
    viol = check(case, res)
    fuzz.record_external(case, res, viol)
    fuzz.write_report()
    if case.get("interrupt") and not viol:
        assert res["exit_code"] == 130, f"SIGINT did not interrupt the run (exit {res['exit_code']})"
    assert not viol, "\n".join(f"{v.key()}: {v.detail}" for v in viol) + f"\nstderr: {res['stderr'][-600:]}"
