"""Fuzz profiles, case generation (hypothesis), execution and the JSON progress report.

Profiles (``SMQTOOL_FUZZ_PROFILE``):

* ``ci`` (default): hypothesis ``derandomize=True`` (a fixed sequence of cases for a
  given version of the suite), about 1,100 in-process cases and a few subprocess cases;
* ``long``: ten times the cases, hypothesis seeded by ``SMQTOOL_FUZZ_SEED`` (default
  20261216), so different seeds explore different cases.

``SMQTOOL_FUZZ_REPORT=path`` writes (and rewrites after every fuzz test) a JSON summary:
cases run/passed/failed per family, per command and per root cause, and every failing
case with its argv, mutation and violations. ``SMQTOOL_FUZZ_BUDGET`` overrides the
per-case time budget [s] (default 20).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st

from tests.fuzz.contract import Violation, check
from tests.fuzz.driver import Worker

PROFILE = os.environ.get("SMQTOOL_FUZZ_PROFILE", "ci")
if PROFILE not in ("ci", "long"):
    raise ValueError(f"SMQTOOL_FUZZ_PROFILE must be ci or long, got {PROFILE!r}")
SEED = int(os.environ.get("SMQTOOL_FUZZ_SEED", "20261216"))
TIME_BUDGET = float(os.environ.get("SMQTOOL_FUZZ_BUDGET", "20"))
MEM_BUDGET = 2 * 2**30
SCALE = 10 if PROFILE == "long" else 1

settings.register_profile(
    "smqtool-fuzz-ci", derandomize=True, database=None, deadline=None, phases=[Phase.generate],
    suppress_health_check=list(HealthCheck), print_blob=False,
)  # fmt: skip
settings.register_profile(
    "smqtool-fuzz-long", derandomize=False, database=None, deadline=None, phases=[Phase.generate],
    suppress_health_check=list(HealthCheck), print_blob=False,
)  # fmt: skip


def generate(strategy: st.SearchStrategy[dict[str, Any]], n: int) -> list[dict[str, Any]]:
    """``n`` cases drawn by hypothesis under the active profile (duplicates removed, order kept)."""
    out: list[dict[str, Any]] = []
    prof = settings.get_profile(f"smqtool-fuzz-{PROFILE}")

    @settings(prof, max_examples=n * SCALE)
    @given(strategy)
    def collect(case: dict[str, Any]) -> None:
        out.append(case)

    if PROFILE == "long":
        collect = seed(SEED)(collect)
    collect()
    seen: set[str] = set()
    uniq = []
    for c in out:
        if c["id"] not in seen:
            seen.add(c["id"])
            uniq.append(c)
    return uniq


class FuzzSession:
    """The worker, the results of every case so far, and the report."""

    def __init__(self) -> None:
        self.base = Path(tempfile.mkdtemp(prefix="smqtool-fuzz-"))
        self.worker = Worker(self.base, TIME_BUDGET, MEM_BUDGET)
        self.results: list[dict[str, Any]] = []
        self.started = time.time()
        self.report_path = os.environ.get("SMQTOOL_FUZZ_REPORT")
        self.warmed = False

    def warm(self) -> None:
        if self.warmed:
            return
        self.worker.start()
        warm_cases = [
            {"argv": ["allocate", "s3q-prototype", "--hover", "--json"]},
            {"argv": ["allocate", "s2q-prototype", "--hover", "--json"]},
            {"argv": ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--samples", "20", "--json"]},
            {"argv": ["certify-trajectory", "s2q-prototype", "s2q-circle", "--samples", "20", "--json"]},
            {"argv": ["simulate", "s3q-prototype", "s3q-hover", "--duration", "0.05", "--no-sets", "--json",
                      "--out", "{tmp}/o", "--plant", "quadrotors", "--scenario", "s3q-hover-lab"]},
            {"argv": ["simulate", "s2q-prototype", "s2q-hover", "--duration", "0.05", "--no-sets", "--json",
                      "--out", "{tmp}/o"]},
            {"argv": ["feasible-set", "compute", "s3q-prototype", "--directions", "16", "--refine", "0", "--json"]},
            {"argv": ["allocate", "collinear-3q", "--hover", "--json"]},
            {"argv": ["simulate", "s3q-prototype", "s3q-hover", "--duration", "0.05", "--no-sets", "--json",
                      "--out", "{tmp}/o"]},
            {"argv": ["simulate", "s2q-prototype", "s2q-hover", "--duration", "0.05", "--no-sets", "--json",
                      "--out", "{tmp}/o", "--plant", "quadrotors", "--scenario", "s2q-circle-lab"]},
        ] + [
            {"argv": ["certify-trajectory", design, "s3q-rectangle", "--samples", "20", "--solver", solver]}
            for design in ("s3q-prototype", "collinear-3q") for solver in ("auto", "socp", "barrier", "dual")
        ] + [
            {"argv": ["allocate", "s2q-prototype", "--hover", "--solver", solver]}
            for solver in ("socp", "barrier", "dual", "closed-form")
        ]  # fmt: skip
        self.worker.warm(warm_cases, ["cvxpy", "matplotlib.pyplot", "trimesh", "scipy.optimize"])
        self.warmed = True

    def run(self, case: dict[str, Any]) -> list[Violation]:
        self.warm()
        res = self.worker.run(case)
        viol = check(case, res)
        self.results.append({
            "id": case["id"], "family": case["family"], "command": case["command"],
            "description": case.get("description", ""), "argv": case["argv"],
            "exit_code": res.get("exit_code"), "wall_s": round(res.get("wall_s") or 0.0, 3),
            "cpu_s": None if res.get("cpu_s") is None else round(res["cpu_s"], 3),
            "stderr": (res.get("stderr") or "")[:400],
            "violations": [{"symptom": x.symptom, "cause": x.cause, "detail": x.detail} for x in viol],
            "files": {k: v for k, v in case.get("files", {}).items() if len(json.dumps(v)) < 20_000},
            "chmod": case.get("chmod", {}), "dirs": case.get("dirs", {}),
        })  # fmt: skip
        return viol

    def run_all(self, cases: list[dict[str, Any]]) -> list[tuple[dict[str, Any], list[Violation]]]:
        failures = []
        for c in cases:
            v = self.run(c)
            if v:
                failures.append((c, v))
        self.write_report()
        return failures

    def record_external(self, case: dict[str, Any], res: dict[str, Any], viol: list[Violation]) -> None:
        self.results.append({
            "id": case["id"], "family": case["family"], "command": case["command"],
            "description": case.get("description", ""), "argv": case["argv"], "exit_code": res.get("exit_code"),
            "wall_s": round(res.get("wall_s") or 0.0, 3), "cpu_s": None, "stderr": (res.get("stderr") or "")[:400],
            "violations": [{"symptom": x.symptom, "cause": x.cause, "detail": x.detail} for x in viol],
            "files": {}, "chmod": case.get("chmod", {}), "dirs": case.get("dirs", {}),
        })  # fmt: skip

    def summary(self) -> dict[str, Any]:
        per_family: dict[str, Any] = defaultdict(
            lambda: Counter({"run": 0, "passed": 0, "failed": 0, "wall_s": 0.0, "max_wall_s": 0.0})
        )
        per_command: dict[str, Any] = defaultdict(
            lambda: Counter({"run": 0, "passed": 0, "failed": 0, "wall_s": 0.0, "max_wall_s": 0.0})
        )
        per_cause: Counter[str] = Counter()
        per_symptom: Counter[str] = Counter()
        examples: dict[str, dict[str, Any]] = {}
        for r in self.results:
            ok = "failed" if r["violations"] else "passed"
            for d in (per_family[r["family"]], per_command[r["command"]]):
                d["run"] += 1
                d[ok] += 1
                d["wall_s"] += r["wall_s"]
                d["max_wall_s"] = max(d["max_wall_s"], r["wall_s"])
            for key in {f"{v['symptom']} | {v['cause']}" for v in r["violations"]}:
                per_cause[key] += 1
                examples.setdefault(key, {"id": r["id"], "description": r["description"], "argv": r["argv"],
                                          "stderr": r["stderr"][:300]})  # fmt: skip
            for s in {v["symptom"] for v in r["violations"]}:
                per_symptom[s] += 1
        n_fail = sum(1 for r in self.results if r["violations"])
        return {
            "profile": PROFILE, "seed": SEED if PROFILE == "long" else "derandomize",
            "time_budget_s": TIME_BUDGET, "elapsed_s": round(time.time() - self.started, 1),
            "perm_enforced": self.worker.perm_enforced, "worker_restarts": self.worker.restarts,
            "product": getattr(self.worker, "product", "?"),
            "cases": len(self.results), "passed": len(self.results) - n_fail, "failed": n_fail,
            "per_family": {k: _rounded(v) for k, v in sorted(per_family.items())},
            "per_command": {k: _rounded(v) for k, v in sorted(per_command.items())},
            "per_symptom": dict(per_symptom.most_common()),
            "per_cause": dict(per_cause.most_common()),
            "cause_examples": examples,
        }  # fmt: skip

    def write_report(self) -> None:
        if not self.report_path:
            return
        doc = self.summary()
        doc["failing_cases"] = [r for r in self.results if r["violations"]]
        doc["all_cases"] = [[r["id"], r["command"], r["exit_code"], r["wall_s"], len(r["violations"]),
                             r["description"][:100]] for r in self.results]  # fmt: skip
        tmp = self.report_path + ".tmp"
        with open(tmp, "w") as fh:
            json.dump(doc, fh, indent=1)
        os.replace(tmp, self.report_path)

    def close(self) -> None:
        self.write_report()
        self.worker.kill()
        shutil.rmtree(self.base, ignore_errors=True)


def _rounded(c: Counter[str]) -> dict[str, Any]:
    return {k: (round(v, 1) if isinstance(v, float) else v) for k, v in c.items()}


def failure_message(failures: list[tuple[dict[str, Any], list[Violation]]], total: int) -> str:
    """Assertion text: counts by root cause, one reproducible example each."""
    by: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for c, vs in failures:
        for key in {v.key() for v in vs}:
            by[key].append(c)
    lines = [f"{len(failures)} of {total} fuzz cases break the input contract ({len(by)} root causes):"]
    for key, cs in sorted(by.items(), key=lambda kv: -len(kv[1]))[:25]:
        ex = cs[0]
        lines.append(f"  [{len(cs):4d}] {key}")
        lines.append(f"         e.g. {ex['description'][:150]!r}: smqtool {' '.join(ex['argv'])[:200]}")
    if len(by) > 25:
        lines.append(f"  ... {len(by) - 25} more root causes (SMQTOOL_FUZZ_REPORT=path for all)")
    return "\n".join(lines)
