"""Fuzz worker process: runs one CLI case at a time in-process (``typer.testing.CliRunner``).

Started by :class:`tests.fuzz.driver.Worker` as ``python -m tests.fuzz._worker RESULT_FD DUMP_FILE``.
It reads one JSON case per line on stdin and writes one JSON result per line on the
pipe ``RESULT_FD``; its own stdout/stderr go to a log file, so stray output of C code
cannot corrupt the protocol. The parent enforces the time and memory budget (it
kills this process and starts another); on ``SIGUSR1`` the Python stack is dumped to
``DUMP_FILE`` (``faulthandler``) so a timed-out case still says where it was.

Case (JSON)::

    {"argv": [...], "files": {rel: spec}, "dirs": {rel: mode}, "chmod": {rel: mode}}

``{tmp}`` in argv is replaced by the case's private folder. A file spec is
``{"b64": ...}`` (bytes), ``{"text": ...}`` or ``{"repeat": [prefix, chunk, count, suffix]}``.
Result: exit code, stdout, stderr, exception (type, message, stack frames), warnings
(category, message, innermost frames), wall and CPU time, and the folder listing
before/after with the text of every new or changed ``.json`` file.
"""

from __future__ import annotations

import base64
import faulthandler
import json
import os
import shutil
import signal
import stat
import sys
import tempfile
import time
import traceback
import warnings
from pathlib import Path
from typing import Any

_MAX_TEXT = 200_000
_MAX_JSON = 4_000_000


def _frames(tb_or_stack: Any) -> list[list[Any]]:
    out = []
    for fr in tb_or_stack:
        out.append([fr.filename, fr.name, fr.lineno])
    return out


def _write_file(path: Path, spec: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if "b64" in spec:
        path.write_bytes(base64.b64decode(spec["b64"]))
    elif "text" in spec:
        path.write_bytes(spec["text"].encode("utf-8", "surrogatepass"))
    else:
        prefix, chunk, count, suffix = spec["repeat"]
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(prefix)
            block = chunk * 1000
            for _ in range(count // 1000):
                fh.write(block)
            fh.write(chunk * (count % 1000))
            fh.write(suffix)


def _snapshot(root: Path) -> dict[str, Any]:
    files: dict[str, list[int]] = {}
    dirs: list[str] = []
    for dirpath, dirnames, filenames in os.walk(root):
        rel = os.path.relpath(dirpath, root)
        for d in dirnames:
            dirs.append(os.path.normpath(os.path.join(rel, d)))
        for f in filenames:
            p = os.path.join(dirpath, f)
            try:
                st = os.lstat(p)
                files[os.path.normpath(os.path.join(rel, f))] = [st.st_size, st.st_mtime_ns]
            except OSError:
                files[os.path.normpath(os.path.join(rel, f))] = [-1, -1]
    return {"files": files, "dirs": sorted(dirs)}


def _unlock(root: Path) -> None:
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = os.path.join(dirpath, name)
            try:
                if not os.path.islink(p):
                    os.chmod(p, stat.S_IRWXU)
            except OSError:
                pass
    try:
        os.chmod(root, stat.S_IRWXU)
    except OSError:
        pass


def _perm_enforced(base: Path) -> bool:
    d = base / "perm-probe"
    d.mkdir()
    os.chmod(d, 0o555)
    try:
        (d / "x").write_text("x")
    except OSError:
        return True
    finally:
        os.chmod(d, 0o755)
        shutil.rmtree(d, ignore_errors=True)
    return False


class _WarningLog:
    """Records every warning with the stack at the point it was issued."""

    def __init__(self) -> None:
        self.items: list[dict[str, Any]] = []

    def showwarning(self, message: Any, category: Any, filename: str, lineno: int, file: Any = None,
                    line: Any = None) -> None:  # fmt: skip
        stack = traceback.extract_stack()[:-1]
        self.items.append({
            "category": category.__name__,
            "message": str(message)[:500],
            "filename": filename,
            "lineno": lineno,
            "stack": _frames(stack[-40:]),
        })  # fmt: skip


def run_case(app: Any, runner: Any, base: Path, case: dict[str, Any]) -> dict[str, Any]:
    root = Path(tempfile.mkdtemp(prefix="case-", dir=base))
    for rel, spec in case.get("files", {}).items():
        _write_file(root / rel, spec)
    for rel in case.get("dirs", {}):
        (root / rel).mkdir(parents=True, exist_ok=True)
    for rel, mode in case.get("chmod", {}).items():
        os.chmod(root / rel, mode)
    (root / "cwd").mkdir(exist_ok=True)
    argv = [a.replace("{tmp}", str(root)) for a in case["argv"]]
    before = _snapshot(root)
    log = _WarningLog()
    old_cwd = os.getcwd()
    os.chdir(root / "cwd")
    exc_info: dict[str, Any] | None = None
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            warnings.showwarning = log.showwarning  # type: ignore[assignment]
            res = runner.invoke(app, argv, catch_exceptions=True, color=False)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        exit_code = res.exit_code
        stdout, stderr = res.stdout, res.stderr
        exc = res.exception
        if exc is not None and not isinstance(exc, SystemExit):
            tb = res.exc_info[2] if res.exc_info else None
            exc_info = {
                "type": type(exc).__name__,
                "message": str(exc)[:1000],
                "frames": _frames(traceback.extract_tb(tb)) if tb is not None else [],
            }
    except BaseException as exc:  # noqa: BLE001 - anything escaping CliRunner is a finding
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        exit_code, stdout, stderr = None, "", ""
        exc_info = {
            "type": type(exc).__name__,
            "message": str(exc)[:1000],
            "frames": _frames(traceback.extract_tb(exc.__traceback__)),
            "escaped_runner": True,
        }
    finally:
        os.chdir(old_cwd)
    after = _snapshot(root)
    json_texts: dict[str, str] = {}
    for rel, meta in after["files"].items():
        if rel.endswith(".json") and before["files"].get(rel) != meta:
            try:
                json_texts[rel] = (root / rel).read_text(encoding="utf-8", errors="replace")[:_MAX_JSON]
            except OSError as e:
                json_texts[rel] = f"<unreadable: {e}>"
    _unlock(root)
    shutil.rmtree(root, ignore_errors=True)
    return {
        "argv": argv,
        "root": str(root),
        "exit_code": exit_code,
        "stdout": stdout[:_MAX_TEXT],
        "stdout_len": len(stdout),
        "stderr": stderr[:_MAX_TEXT],
        "exception": exc_info,
        "warnings": log.items[:50],
        "n_warnings": len(log.items),
        "wall_s": wall,
        "cpu_s": cpu,
        "before": before,
        "after": after,
        "json_files": json_texts,
    }


def main() -> None:
    result_fd = int(sys.argv[1])
    dump_path = sys.argv[2]
    base = Path(sys.argv[3])
    base.mkdir(parents=True, exist_ok=True)
    dump = open(dump_path, "w")  # noqa: SIM115 - kept open for faulthandler
    faulthandler.register(signal.SIGUSR1, file=dump, all_threads=False)
    out = os.fdopen(result_fd, "w", buffering=1)
    os.environ.setdefault("MPLBACKEND", "Agg")
    from typer.testing import CliRunner

    from smqtool.cli import app

    runner = CliRunner()
    import smqtool

    ready = {"ready": True, "pid": os.getpid(), "perm_enforced": _perm_enforced(base), "product": smqtool.__file__}
    out.write(json.dumps(ready) + "\n")
    for line in sys.stdin:
        if not line.strip():
            continue
        case = json.loads(line)
        if case.get("import"):
            for mod in case["import"]:
                try:
                    __import__(mod)
                except Exception:  # noqa: BLE001 - a missing optional module is reported by the cases
                    pass
            out.write(json.dumps({"ok": True}) + "\n")
            continue
        result = run_case(app, runner, base, case)
        out.write(json.dumps(result) + "\n")


if __name__ == "__main__":
    main()
