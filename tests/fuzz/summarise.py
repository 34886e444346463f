"""Markdown tables from a fuzz report: ``python -m tests.fuzz.summarise REPORT.json [--examples | --groups]``.

The report is the file written with ``SMQTOOL_FUZZ_REPORT=REPORT.json python -m pytest tests/fuzz``.
Prints the totals per family and per command, and the failing cases grouped by root
cause (symptom | where), each with a count and one reproducing invocation.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from collections.abc import Callable
from typing import Any


def _argv(r: dict[str, Any]) -> str:
    s = " ".join(a if a and " " not in a and "\n" not in a else repr(a) for a in r["argv"])
    return ("smqtool " + s)[:220]


def summarise(doc: dict[str, Any], examples: bool = True) -> str:
    out = [f"profile `{doc['profile']}`, {doc['cases']} cases, {doc['passed']} passed, {doc['failed']} failed "
           f"({100 * doc['failed'] / max(1, doc['cases']):.1f} %), {doc['elapsed_s']} s, "
           f"worker restarts {doc['worker_restarts']}, product `{doc.get('product', '?')}`", ""]  # fmt: skip
    for title, key in (("family", "per_family"), ("command", "per_command")):
        out += [f"| {title} | run | passed | failed | wall [s] | slowest [s] |", "|---|---|---|---|---|---|"]
        for k, v in doc[key].items():
            out.append(f"| {k} | {v.get('run', 0)} | {v.get('passed', 0)} | {v.get('failed', 0)} | "
                       f"{v.get('wall_s', 0):.1f} | {v.get('max_wall_s', 0):.1f} |")  # fmt: skip
        out.append("")
    out += _exit_codes(doc)
    by: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in doc.get("failing_cases", []):
        for key in {f"{v['symptom']} | {v['cause']}" for v in r["violations"]}:
            by[key].append(r)
    out += ["| cases | symptom | where / cause | example (mutation) |", "|---|---|---|---|"]
    for key, rs in sorted(by.items(), key=lambda kv: (-len(kv[1]), kv[0])):
        sym, cause = key.split(" | ", 1)
        out.append(f"| {len(rs)} | {sym} | `{cause}` | {rs[0]['description'][:90].replace('|', '/')} |")
    if examples:
        out += ["", "Reproducing invocations (`{tmp}` = the case folder holding the mutated file):", ""]
        for key, rs in sorted(by.items(), key=lambda kv: (-len(kv[1]), kv[0])):
            r = rs[0]
            detail = next((v["detail"] for v in r["violations"] if f"{v['symptom']} | {v['cause']}" == key), "")
            out.append(f"- **{key}** ({len(rs)}): {r['description'][:120]}  ")
            out.append(f"  `{_argv(r)}` -> exit {r['exit_code']}; {detail[:200]!r}")
    return "\n".join(out)


def _exit_codes(doc: dict[str, Any]) -> list[str]:
    """A table of exit codes per command (from ``all_cases``: id, command, exit, wall, violations, description)."""
    counts: dict[str, dict[Any, int]] = defaultdict(lambda: defaultdict(int))
    for row in doc.get("all_cases", []):
        counts[row[1]][row[2]] += 1
        counts["all"][row[2]] += 1
    codes = sorted({c for d in counts.values() for c in d}, key=lambda c: (c is None, c if c is not None else 0))
    out = ["| command | " + " | ".join(f"exit {c}" for c in codes) + " |", "|---|" + "---|" * len(codes)]
    for cmd in sorted(k for k in counts if k != "all") + ["all"]:
        out.append(f"| {cmd} | " + " | ".join(str(counts[cmd].get(c, 0)) for c in codes) + " |")
    return [*out, ""]


# (group, test on "symptom | cause | detail | description"), first match wins; the groups first
GROUPS: list[tuple[str, Callable[[str], bool]]] = [
    ("product does not import (code mid-change)", lambda k: k.startswith("product does not import")),
    (
        "G1 integer too large for a float (OverflowError in io/schema.py:number)",
        lambda k: (
            "OverflowError at smqtool/io/schema.py" in k
            or ("10**400" in k and k.startswith(("traceback printed", "stdout of --json")))
        ),
    ),
    ("G6 deeply nested YAML (RecursionError)", lambda k: "RecursionError" in k),
    (
        "G7 non-string / unhashable mapping key (TypeError)",
        lambda k: "_mapping_no_duplicates" in k or "TypeError at smqtool/design" in k,
    ),
    ("G13 Ctrl-C", lambda k: "Ctrl-C" in k),
    ("G9 NaN/Infinity in simulate JSON / metrics.json", lambda k: k.startswith("NaN/Infinity") and "simulate" in k),
    ("G10 NaN/Infinity in other JSON", lambda k: k.startswith("NaN/Infinity")),
    (
        "G8 no resource bound (time/memory budget, slow or unnamed refusal)",
        lambda k: (
            k.startswith(("time budget", "memory budget", "refusal took"))
            or "exceed the limit" in k
            or "out of memory" in k
            or "fibonacci_sphere" in k
        ),
    ),
    ("N4 tiny --dpi crashes the figure writer", lambda k: "--dpi" in k and "uncaught exception" in k),
    ("G12 newline of the input echoed (multi-line error)", lambda k: "newline of the input echoed" in k),
    (
        "G11 click usage error (several lines / 'Error:' not 'error:'; also unreadable --gains/--wrenches)",
        lambda k: "click usage error" in k or "does not start with 'error:'" in k,
    ),
    (
        "G4 --out / output path problems",
        lambda k: any(
            w in k
            for w in (
                "PermissionError at smqtool/_atomic",
                "FileExistsError",
                "NotADirectoryError",
                "OSError at smqtool/_atomic",
                "sim_report.py:write_simulation_outputs",
                "OSError at smqtool/cli",
                "files left after",
                "empty folder left",
                "temporary file left",
                "existing file overwritten",
                "save_figure",
                "IsADirectoryError",
            )
        ),
    ),
    (
        "G5 unreadable / unopenable input (PermissionError, name too long...)",
        lambda k: any(
            w in k for w in ("PermissionError", "OSError at smqtool/design", "resolve_", "_resolve", "cannot read")
        ),
    ),
    (
        "G2 huge value reaches trajectory/simulation/TOPP unchecked",
        lambda k: any(
            w in k
            for w in (
                "smqtool/trajectory/",
                "smqtool/simulation/",
                "topp",
                "NaN or infinite",
                "smqtool/report/sim_report",
                "smqtool/control/",
            )
        ),
    ),
    (
        "G3 finite huge value: RuntimeWarnings in io/model/allocation/wrenchset",
        lambda k: (
            ("Warning" in k.split(" | ")[0] or "warning printed" in k)
            and any(
                w in k
                for w in (
                    "smqtool/io/",
                    "smqtool/model/",
                    "smqtool/allocation/",
                    "smqtool/wrenchset/",
                    "allocate",
                    "check-design",
                    "feasible-set",
                )
            )
            or "Warning" in k.split(" | ")[0]
        ),
    ),
    (
        "N1 solver failure on well-formed extreme input reported as exit 2 without file/field",
        lambda k: "Clarabel" in k or "projection ended" in k or "Solver" in k,
    ),
    ("N2 extra lines on stderr (progress bar / blank line) before the error", lambda k: "lines on stderr" in k),
    ("N3 error line does not name the file/option or field", lambda k: "does not name" in k),
]


def group_of(v: dict[str, Any], r: dict[str, Any]) -> str:
    key = f"{v['symptom']} | {v['cause']} | {v['detail']} | {r['description']}"
    return next((g for g, test in GROUPS if test(key)), "other: " + v["symptom"])


def groups(doc: dict[str, Any]) -> str:
    """Failing cases per group (a case counts once per group it falls in)."""
    by: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in doc.get("failing_cases", []):
        for g in {group_of(v, r) for v in r["violations"]}:
            by[g].append(r)
    out = ["| group | cases | families | example |", "|---|---|---|---|"]
    for g, rs in sorted(by.items()):
        fams = ", ".join(sorted({r["family"] for r in rs}))
        out.append(f"| {g} | {len(rs)} | {fams} | {rs[0]['description'][:80].replace('|', '/')} |")
    return "\n".join(out)


def main() -> None:
    doc = json.load(open(sys.argv[1]))
    if "--groups" in sys.argv:
        print(groups(doc))
        return
    print(summarise(doc, examples="--examples" in sys.argv))


if __name__ == "__main__":
    main()
