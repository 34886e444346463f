"""Recreate a failing fuzz case: ``python -m tests.fuzz.replay REPORT.json CASE_ID DIR``.

Writes the case's input files into DIR (modes applied) and prints the command to run
(``{tmp}`` replaced by DIR). Case ids are in the report's ``failing_cases``.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
from pathlib import Path

from tests.fuzz._worker import _write_file


def main() -> None:
    report, case_id, folder = sys.argv[1], sys.argv[2], Path(sys.argv[3])
    doc = json.load(open(report))
    case = next((c for c in doc["failing_cases"] if c["id"] == case_id), None)
    if case is None:
        raise SystemExit(f"no failing case {case_id!r} in {report}")
    folder.mkdir(parents=True, exist_ok=True)
    for rel, spec in case.get("files", {}).items():
        _write_file(folder / rel, spec)
    for rel in case.get("dirs", {}):
        (folder / rel).mkdir(parents=True, exist_ok=True)
    for rel, mode in case.get("chmod", {}).items():
        os.chmod(folder / rel, mode)
    argv = [a.replace("{tmp}", str(folder)) for a in case["argv"]]
    print(f"# {case['description']}")
    for v in case["violations"]:
        print(f"# {v['symptom']} | {v['cause']}")
    print("smqtool " + " ".join(shlex.quote(a) for a in argv))


if __name__ == "__main__":
    main()
