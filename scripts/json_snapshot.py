"""Record or compare the ``--json`` output of every CLI command on every bundled file.

Used to show that a refactor leaves behaviour unchanged: record a snapshot before the change,
then compare after it. Floats are compared to a relative tolerance (float printing and
summation order may differ in the last digits); everything else must be equal.

Usage::

    python scripts/json_snapshot.py record DIR
    python scripts/json_snapshot.py compare DIR [--rtol 1e-9]
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

DESIGNS = ["s2q-prototype", "s3q-prototype", "s3q-tilted", "s4q-square", "s6q-hexagon", "collinear-3q"]
TASKS = {
    "s3q-prototype": [
        "s3q-hover",
        "s3q-rectangle",
        "s3q-figure-eight",
        "s3q-hover-aggressive",
        "s3q-rectangle-aggressive",
    ],
    "s2q-prototype": ["s2q-hover", "s2q-circle", "s2q-circle-aggressive"],
}
SCENARIOS = [
    ("s2q-prototype", "s2q-circle", "s2q-circle-lab", []),
    ("s2q-prototype", "s2q-hover", "s2q-contact", []),
    ("s3q-prototype", "s3q-hover", "s3q-hover-lab", []),
    ("s3q-prototype", "s3q-hover", "s3q-interaction", ["--duration", "25"]),
    ("s3q-prototype", "s3q-rectangle", "s3q-rectangle-lab", []),
]


def cases() -> list[tuple[str, list[str]]]:
    """Every (name, argv) pair whose ``--json`` output is recorded."""
    out: list[tuple[str, list[str]]] = []
    for d in DESIGNS:
        out.append((f"check-design.{d}", ["check-design", d, "--json"]))
        out.append((f"feasible-set.{d}", ["feasible-set", "compute", d, "--json"]))
        out.append((f"allocate-hover.{d}", ["allocate", d, "--hover", "--json"]))
    for d, tasks in TASKS.items():
        for t in tasks:
            out.append((f"certify.{d}.{t}", ["certify-trajectory", d, t, "--json", "--time-scale"]))
    for d, t, s, extra in SCENARIOS:
        for plant in ("rigid", "quadrotors"):
            out.append(
                (
                    f"simulate.{s}.{plant}",
                    ["simulate", d, t, "--scenario", s, "--plant", plant, "--json", "--no-sets", *extra],
                )
            )
    return out


def run(argv: list[str], workdir: Path) -> dict:
    """Run one smqtool command in ``workdir`` and parse its JSON (stdout) with its exit code."""
    proc = subprocess.run([sys.executable, "-m", "smqtool", *argv], capture_output=True, text=True, cwd=workdir)
    try:
        payload = json.loads(proc.stdout)
    except json.JSONDecodeError:
        payload = {"_stdout": proc.stdout, "_stderr": proc.stderr.strip().splitlines()[-1:]}
    return {"exit": proc.returncode, "json": payload}


def strip_paths(obj):
    """Drop values that name temporary or absolute paths (they differ between runs)."""
    if isinstance(obj, dict):
        return {k: strip_paths(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [strip_paths(v) for v in obj]
    if isinstance(obj, str) and ("/" in obj) and (obj.startswith("/") or obj.startswith(".")):
        return "<path>"
    return obj


#: Keys whose values are measured wall-clock figures: they differ from run to run.
TIMING_KEYS = {"real_time_factor", "wall_time_s", "runtime_s", "solve_time_s", "compile_time_s"}
#: Keys added to ``metrics.json`` after the baseline (issue 12): ``outcome`` and ``warnings`` are new, and
#: ``provenance`` holds the run's time and command line (different every run): not reported as new, not compared.
ADDED_KEYS = {"outcome", "warnings", "provenance"}


def diff(a, b, rtol: float, where: str = "") -> list[str]:
    """Differences between two JSON values, floats within ``rtol`` (and 1e-12 absolute)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = [f"{where}.{k}: missing after" for k in a.keys() - b.keys()]
        out += [f"{where}.{k}: new after" for k in b.keys() - a.keys() - ADDED_KEYS]
        for k in a.keys() & b.keys() - TIMING_KEYS - ADDED_KEYS:
            out += diff(a[k], b[k], rtol, f"{where}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: length {len(a)} -> {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b, strict=True)) for d in diff(x, y, rtol, f"{where}[{i}]")]
    if isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, int | float) or not isinstance(b, int | float):
        return [] if a == b else [f"{where}: {a!r} -> {b!r}"]
    if math.isclose(a, b, rel_tol=rtol, abs_tol=1e-12):
        return []
    return [f"{where}: {a!r} -> {b!r}"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mode", choices=["record", "compare"])
    ap.add_argument("dir", type=Path)
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--only", default="", help="Only cases whose name contains this text.")
    args = ap.parse_args()
    args.dir.mkdir(parents=True, exist_ok=True)
    work = args.dir / "_work"
    work.mkdir(exist_ok=True)
    bad = 0
    for name, argv in cases():
        if args.only and args.only not in name:
            continue
        got = strip_paths(run(argv, work))
        path = args.dir / f"{name}.json"
        if args.mode == "record":
            path.write_text(json.dumps(got, indent=1, sort_keys=True))
            print(f"recorded {name}: exit {got['exit']}")
            continue
        want = json.loads(path.read_text())
        d = diff(want, got, args.rtol)
        bad += bool(d)
        print(f"{'SAME' if not d else 'DIFF'} {name}" + "".join(f"\n    {x}" for x in d[:10]))
    if args.mode == "compare":
        print(f"{bad} case(s) differ")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
