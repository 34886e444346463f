"""First-run (cold) and warm times of the README's first command, HEAD vs working tree (issue 12, cold start).

Run: ``pytest tests/benchmarks/bench_first_run.py -o addopts="" -s`` (several minutes: two
fresh installs and two cold runs). A thin wrapper of ``scripts/bench_first_run.py``
(``--install reuse``: a fresh clone and virtual environment per tree, the dependencies
linked from this environment, an empty numba cache). The baseline is HEAD, measured in
the same run; the figures are wall and CPU time (getrusage of the child) per run.
The targets of the issue (cold <= 25 s, warm <= 5 s, check-design <= 1.5 s) are printed
next to the figures, not asserted: they depend on the machine and its load.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _script():
    spec = importlib.util.spec_from_file_location("bench_first_run", ROOT / "scripts" / "bench_first_run.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_first_run_cold_and_warm_head_vs_worktree(tmp_path):
    mod = _script()
    out = tmp_path / "bench.json"
    code = mod.main(["--trees", "head,worktree", "--install", "reuse", "--json", str(out)])
    assert code == 0, "a benchmarked command failed (see stderr)"
    res = {r["tree"]: {t["label"]: t for t in r["runs"]} for r in json.loads(out.read_text())}
    head, work = res["head"], res["worktree"]
    for label, target in (("run cold", 25.0), ("run warm 2", 5.0), ("check-design warm 2", 1.5)):
        h, w = head[label], work[label]
        print(
            f"{label:<20} HEAD {h['wall_s']:7.2f} s wall {h['cpu_s']:7.2f} s CPU | worktree {w['wall_s']:7.2f} s wall "
            f"{w['cpu_s']:7.2f} s CPU | CPU ratio {h['cpu_s'] / w['cpu_s']:.2f}x | target {target:g} s"
        )
    assert work["run cold"]["notice"], "the cold run did not print the compile notice"
    assert not work["run warm 2"]["notice"], "a warm run printed the compile notice"
