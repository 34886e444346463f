"""The README's promise for hostile input, as checks on one case's result.

Contract (every case):

* exit code in {0 success, 1 failed verdict, 2 bad input, 3 could not decide} (130 only when
  the case interrupted the process), and none of the case's ``forbid_exit`` (the edge designs of
  ``edge.py`` forbid 3: a well-formed design gets an answer); never a traceback on stdout/stderr, never an uncaught
  exception in-process, never a warning (RuntimeWarning or any other warning a user would see);
* exit 2: stderr is exactly one line starting ``error:`` that names the file (or option) and,
  for a mutation of one field, that field (or its line number);
* every JSON printed (``--json``) or written parses with a strict parser (no NaN/Infinity); the
  one exception is the documented refusal of ``simulate``/``run`` on a design that cannot hover
  (exit 1, one ``cannot hover at level attitude: ...`` line, nothing on stdout);
* exit 2, 3 or 130: the case's folder (``--out`` and the working folder) is unchanged: no new
  file, no new folder; any exit: no temporary ``.part`` file left, no input file changed;
* stdout tables show no ``nan``;
* time: within the case budget (CPU time of the worker; the machine is shared); a refusal of
  work over a budget (exit 2, message about a limit) within ``REFUSAL_CPU_S`` of CPU time.

A violation is ``(symptom, cause)``: ``symptom`` is the broken promise, ``cause`` groups
violations of one root cause (the innermost smqtool frame for exceptions, warnings and
timeouts; the command and JSON key for NaN; the message shape for stderr problems).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Any

from tests.fuzz.driver import innermost_product_frame

ALLOWED_EXIT = {0, 1, 2, 3}
REFUSAL_CPU_S = 1.0
_IGNORED_WARNINGS = {"DeprecationWarning", "PendingDeprecationWarning", "ImportWarning", "ResourceWarning"}
_BUDGET_WORDS = re.compile(r"exceed|limit|budget|too (many|large|long|big)|out of memory", re.IGNORECASE)
_LINE_COL = re.compile(r"\bline \d+")
#: A verdict given as one line on stderr with nothing on stdout, also with --json (documented refusals).
_REFUSED_VERDICT = re.compile(r"cannot hover at level attitude: [^\n]*\n?\Z")
_NAN_TEXT = re.compile(r"(?<![A-Za-z_])nan(?![A-Za-z_])", re.IGNORECASE)


@dataclass(frozen=True)
class Violation:
    symptom: str
    cause: str
    detail: str = ""

    def key(self) -> str:
        return f"{self.symptom} | {self.cause}"


class _NonFinite(ValueError):
    pass


def _reject(token: str) -> Any:
    raise _NonFinite(token)


def strict_json(text: str) -> tuple[Any, str | None]:
    """Parse with NaN/Infinity rejected; returns (value, problem or None)."""
    try:
        return json.loads(text, parse_constant=_reject), None
    except _NonFinite as e:
        return None, f"non-finite constant {e}"
    except ValueError as e:
        return None, f"invalid JSON: {e}"


def first_nonfinite_key(text: str) -> str:
    """Dotted path (list indices as []) of the first NaN/Infinity in a JSON document."""
    try:
        doc = json.loads(text)
    except ValueError:
        return "?"

    def walk(x: Any, path: str) -> str | None:
        if isinstance(x, float) and (x != x or x in (float("inf"), float("-inf"))):
            return path or "<root>"
        if isinstance(x, dict):
            for k, v in x.items():
                r = walk(v, f"{path}.{k}" if path else str(k))
                if r:
                    return r
        if isinstance(x, list):
            for v in x:
                r = walk(v, path + "[]")
                if r:
                    return r
        return None

    return walk(doc, "") or "?"


def _stderr_lines(stderr: str) -> list[str]:
    s = stderr.rstrip("\n")
    return s.split("\n") if s else []


def _mentions(line: str, tokens: list[str]) -> bool:
    low = line.lower()
    return any(t and t.lower() in low for t in tokens)


def check(case: dict[str, Any], res: dict[str, Any]) -> list[Violation]:
    """Every broken promise of one case (empty when the case passes)."""
    cmd = case["command"]
    v: list[Violation] = []
    aborted = res.get("aborted")
    if aborted:
        where = innermost_product_frame(res.get("stack") or [])
        compiling = any("numba/core/compiler" in f[0] or f[1] == "_compile_for_args" for f in res.get("stack") or [])
        if compiling:
            where += " (numba compiling: kernel cache invalidated by an edit?)"
        if aborted == "timeout":
            v.append(Violation("time budget exceeded", f"{cmd}: running in {where}",
                               f"{res.get('cpu_s') or 0:.1f} s CPU, {res['wall_s']:.1f} s wall"))  # fmt: skip
        elif aborted == "memory":
            v.append(Violation("memory budget exceeded", f"{cmd}: in {where}", f"{res['peak_rss'] / 2**30:.1f} GiB"))
        else:
            v.append(Violation("process died", f"{cmd}: signal/exit {res.get('signal')}"))
        return v
    exc = res.get("exception")
    if exc:
        where = innermost_product_frame(exc.get("frames") or [])
        if exc["type"] in ("ImportError", "ModuleNotFoundError") and where.endswith(":<module>"):
            v.append(Violation("product does not import (code mid-change?)", f"{exc['type']} at {where}",
                               exc.get("message", "")[:200]))  # fmt: skip
        else:
            v.append(Violation("uncaught exception", f"{exc['type']} at {where}", exc.get("message", "")[:200]))
    out, err = res.get("stdout", ""), res.get("stderr", "")
    if "Traceback (most recent call last)" in out + err:
        v.append(Violation("traceback printed", f"{cmd}", err[-300:]))
    for w in res.get("warnings", []):
        if w["category"] in _IGNORED_WARNINGS:
            continue
        where = innermost_product_frame(w.get("stack") or [[w["filename"], "?", w["lineno"]]])
        v.append(Violation(f"{w['category']} issued", f"at {where}", w["message"][:200]))
    if res.get("subprocess") and re.search(r"\w+Warning: ", err):
        v.append(Violation("warning printed", f"{cmd}", err[:300]))
    code = res.get("exit_code")
    interrupted = case.get("interrupt", False)
    allowed = ALLOWED_EXIT | ({130} if interrupted else set())
    if code not in allowed and not exc:
        v.append(Violation("exit code outside {0,1,2,3}", f"{cmd}: exit {code}"))
    if interrupted and code != 130 and code not in ALLOWED_EXIT:
        v.append(Violation("Ctrl-C not handled", f"{cmd}: exit {code}"))
    if code in case.get("forbid_exit", ()):
        v.append(Violation(f"exit {code} on a well-formed edge design", f"{cmd}: {case['family']}", err[-300:]))
    lines = _stderr_lines(err)
    if code == 2:
        v.extend(_check_refusal(case, res, lines))
    elif code == 130 and interrupted and len(lines) > 1:
        v.append(Violation("Ctrl-C message not one line", f"{cmd}", err[:300]))
    v.extend(_check_json(case, res))
    v.extend(_check_files(case, res))
    if code in (0, 1) and "--json" not in case["argv"] and _NAN_TEXT.search(out):
        v.append(Violation("nan in printed output", f"{cmd}", _NAN_TEXT.search(out).group(0)))
    return v


def _check_refusal(case: dict[str, Any], res: dict[str, Any], lines: list[str]) -> list[Violation]:
    cmd = case["command"]
    v: list[Violation] = []
    if len(lines) != 1:
        if any(ln.startswith("Usage:") for ln in lines):
            v.append(Violation("exit 2 without one error line", "click usage error (several lines)",
                               " / ".join(lines)[:300]))  # fmt: skip
        elif len(lines) == 0:
            v.append(Violation("exit 2 without one error line", f"{cmd}: nothing on stderr"))
        elif case.get("newline_input"):
            v.append(Violation("exit 2 without one error line", "newline of the input echoed in the message",
                               " / ".join(lines)[:300]))  # fmt: skip
        else:
            v.append(Violation("exit 2 without one error line", f"{cmd}: {len(lines)} lines on stderr",
                               " / ".join(lines)[:300]))  # fmt: skip
        return v
    line = lines[0]
    if not line.startswith("error:"):
        v.append(Violation("error line does not start with 'error:'", f"{cmd}", line[:300]))
        return v
    names = case.get("expect_names") or []
    if names and not _mentions(line, names):
        v.append(Violation("error line does not name the file/option", f"{cmd}: {case['family']}",
                           f"want one of {names}: {line[:300]}"))  # fmt: skip
    fields = case.get("expect_fields") or []
    if fields and not _mentions(line, fields) and not _LINE_COL.search(line):  # a line number locates it too
        v.append(Violation("error line does not name the field", f"{cmd}: {case['family']}",
                           f"want one of {fields}: {line[:300]}"))  # fmt: skip
    cpu = res.get("cpu_s")
    if cpu is not None and cpu > REFUSAL_CPU_S and _BUDGET_WORDS.search(line):
        v.append(Violation(f"refusal took > {REFUSAL_CPU_S:g} s CPU", f"{cmd}", f"{cpu:.2f} s CPU: {line[:200]}"))
    return v


def _check_json(case: dict[str, Any], res: dict[str, Any]) -> list[Violation]:
    cmd = case["command"]
    v: list[Violation] = []
    code = res.get("exit_code")
    out = res.get("stdout", "")
    if code == 1 and not out.strip() and _REFUSED_VERDICT.match(res.get("stderr", "")):
        pass  # simulate/run refusing a design that cannot hover: one line, nothing on stdout (docs/reports.md)
    elif "--json" in case["argv"] and (code in (0, 1) or (code == 3 and out.strip())) and not res.get("exception"):
        if res.get("stdout_len", len(out)) > len(out):
            pass  # truncated by the worker: too big to check here
        else:
            _, problem = strict_json(out)
            if problem and problem.startswith("non-finite"):
                v.append(Violation("NaN/Infinity in JSON", f"{cmd} stdout: {first_nonfinite_key(out)}", problem))
            elif problem:
                v.append(Violation("stdout of --json is not JSON", f"{cmd}", problem[:200]))
    for rel, text in res.get("json_files", {}).items():
        _, problem = strict_json(text)
        name = rel.rsplit("/", 1)[-1]
        name = re.sub(r"^.*-(certify|metrics)", r"*-\1", name)
        if problem and problem.startswith("non-finite"):
            v.append(Violation("NaN/Infinity in JSON", f"{cmd} file {name}: {first_nonfinite_key(text)}", problem))
        elif problem:
            v.append(Violation("written JSON file is not JSON", f"{cmd} file {name}", problem[:200]))
    return v


def _check_files(case: dict[str, Any], res: dict[str, Any]) -> list[Violation]:
    cmd = case["command"]
    v: list[Violation] = []
    before, after = res.get("before"), res.get("after")
    if not before or not after:
        return v
    bf, af = before["files"], after["files"]
    new_files = sorted(set(af) - set(bf))
    changed_inputs = sorted(k for k in bf if k in af and af[k] != bf[k])
    new_dirs = sorted(set(after["dirs"]) - set(before["dirs"]))
    parts = [f for f in new_files if ".part" in f.rsplit("/", 1)[-1]]
    if parts:
        v.append(Violation("temporary file left behind", f"{cmd}", ", ".join(parts[:5])))
    if changed_inputs:
        v.append(Violation("existing file overwritten/changed", f"{cmd}", ", ".join(changed_inputs[:5])))
    if res.get("exit_code") in (2, 3, 130) or res.get("exception"):
        if new_files:
            v.append(Violation("files left after a failed run", f"{cmd}", ", ".join(new_files[:5])))
        elif new_dirs:
            v.append(Violation("empty folder left after a failed run", f"{cmd}", ", ".join(new_dirs[:5])))
    return v
