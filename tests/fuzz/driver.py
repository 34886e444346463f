"""Parent side of the fuzz harness: a worker process with a time and a memory budget per case.

Cases run in-process in a long-lived worker (:mod:`tests.fuzz._worker`, ``CliRunner``),
so one case costs what the command costs, not an interpreter start. A case that
runs past its budget or past the memory limit gets its Python stack dumped
(``SIGUSR1`` + ``faulthandler``), then the worker is killed and replaced; the
case is reported as ``timeout`` or ``memory`` with the innermost smqtool frame.

When the tests run as root, the worker is started without ``CAP_DAC_OVERRIDE``
and ``CAP_DAC_READ_SEARCH`` (``prctl(PR_CAPBSET_DROP)`` before exec), so read-only
folders and unreadable files behave as they do for a normal user.
"""

from __future__ import annotations

import ctypes
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from tests.fuzz._worker import _snapshot, _unlock, _write_file

REPO = Path(__file__).resolve().parents[2]

_PR_CAPBSET_DROP = 24
_CAP_DAC_OVERRIDE, _CAP_DAC_READ_SEARCH = 1, 2


_PR_SET_PDEATHSIG = 1


def drop_dac_caps() -> None:
    """``preexec_fn``: die with the parent; drop the capabilities that let root ignore file modes."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.geteuid() != 0:
        return
    for cap in (_CAP_DAC_OVERRIDE, _CAP_DAC_READ_SEARCH):
        libc.prctl(_PR_CAPBSET_DROP, cap, 0, 0, 0)


def child_env() -> dict[str, str]:
    """Environment of the worker and of subprocess cases."""
    env = dict(os.environ)
    env["MPLBACKEND"] = "Agg"
    paths = [str(REPO)]
    product = os.environ.get("SMQTOOL_FUZZ_PRODUCT")  # another copy of the package to test (e.g. a git archive)
    if product:
        paths.insert(0, product)
    env["PYTHONPATH"] = os.pathsep.join(paths + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["COLUMNS"] = "120"
    env.pop("PYTEST_CURRENT_TEST", None)
    return env


def _rss_bytes(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process (all its threads) [s]."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return 0.0


def innermost_product_frame(frames: list[list[Any]]) -> str:
    """``smqtool/pkg/mod.py:function`` of the innermost frame inside the product, else of the innermost frame."""
    for filename, func, _line in reversed(frames):
        p = filename.replace("\\", "/")
        if "/smqtool/" in p and "/tests/" not in p:
            return p[p.rindex("/smqtool/") + 1 :] + ":" + func
    if frames:
        filename, func, _line = frames[-1]
        return f"{Path(filename).name}:{func}"
    return "?"


def parse_faulthandler_dump(text: str) -> list[list[Any]]:
    """Frames (outermost first) of the last stack in a faulthandler dump."""
    blocks = text.strip().split("Current thread")
    last = blocks[-1] if blocks else ""
    frames = []
    for line in last.splitlines():
        line = line.strip()
        if line.startswith('File "'):
            try:
                fname = line.split('"')[1]
                rest = line.split('"', 2)[2]
                lineno = int(rest.split("line")[1].split()[0])
                func = rest.split(" in ")[-1].strip()
            except (IndexError, ValueError):
                continue
            frames.append([fname, func, lineno])
    frames.reverse()  # faulthandler prints most recent call first
    return frames


class Worker:
    """One worker process; :meth:`run` returns the worker's result, or a timeout/memory record."""

    def __init__(self, base: Path, time_budget: float, mem_budget: int) -> None:
        self.base = base
        self.time_budget = time_budget
        self.mem_budget = mem_budget
        self.proc: subprocess.Popen[bytes] | None = None
        self.perm_enforced = False
        self.restarts = 0
        self.log_path = base / "worker.log"

    def start(self) -> None:
        r, w = os.pipe()
        self.dump_path = self.base / f"stack-{self.restarts}.txt"
        log = open(self.log_path, "ab")  # noqa: SIM115 - handed to the child
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "tests.fuzz._worker", str(w), str(self.dump_path), str(self.base / "cases")],
            stdin=subprocess.PIPE, stdout=log, stderr=log, pass_fds=(w,), cwd=str(self.base),
            env=child_env(), preexec_fn=drop_dac_caps,
        )  # fmt: skip
        os.close(w)
        log.close()
        self.rfile = os.fdopen(r, "r")
        ready = self._read(timeout=120.0)
        if ready is None:
            raise RuntimeError(f"fuzz worker did not start; see {self.log_path}")
        self.perm_enforced = bool(ready.get("perm_enforced"))
        self.product = ready.get("product", "?")

    def _read(self, timeout: float) -> dict[str, Any] | None:
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            ready, _, _ = select.select([self.rfile], [], [], min(0.1, left))
            if ready:
                line = self.rfile.readline()
                if not line:
                    return {"_died": True}
                return json.loads(line)
            if self.proc is not None and self.proc.poll() is not None:
                line = self.rfile.readline()
                return json.loads(line) if line else {"_died": True}

    def _send(self, obj: dict[str, Any]) -> None:
        assert self.proc is not None and self.proc.stdin is not None
        self.proc.stdin.write((json.dumps(obj) + "\n").encode())
        self.proc.stdin.flush()

    def warm(self, cases: list[dict[str, Any]], modules: list[str]) -> None:
        """Import modules and run cases untimed (numba caches, cvxpy, matplotlib)."""
        if self.proc is None:
            self.start()
        self._send({"import": modules})
        self._read(timeout=300.0)
        for c in cases:
            self._send(c)
            self._read(timeout=300.0)

    def kill(self) -> None:
        if self.proc is not None:
            try:
                self.proc.kill()
                self.proc.wait(timeout=10)
            except (OSError, subprocess.TimeoutExpired):
                pass
            try:
                self.rfile.close()
            except OSError:
                pass
        self.proc = None

    def run(self, case: dict[str, Any]) -> dict[str, Any]:
        if self.proc is None or self.proc.poll() is not None:
            self.start()
        assert self.proc is not None
        self._send(case)
        t0 = time.monotonic()
        cpu0 = _cpu_seconds(self.proc.pid)
        peak = 0
        while True:
            ready, _, _ = select.select([self.rfile], [], [], 0.1)
            if ready:
                line = self.rfile.readline()
                if line:
                    res = json.loads(line)
                    res["peak_rss"] = max(peak, _rss_bytes(self.proc.pid))
                    return res
                return self._dead(case, time.monotonic() - t0, peak)
            if self.proc.poll() is not None:
                return self._dead(case, time.monotonic() - t0, peak)
            peak = max(peak, _rss_bytes(self.proc.pid))
            elapsed = time.monotonic() - t0
            cpu = _cpu_seconds(self.proc.pid) - cpu0
            # the budget is CPU time (the machine is shared), with a wall-clock cap of 3x
            over_time = cpu > self.time_budget or elapsed > 3 * self.time_budget
            if over_time or peak > self.mem_budget:
                return self._abort(case, "timeout" if over_time else "memory", elapsed, peak, cpu)

    def _stack(self) -> list[list[Any]]:
        assert self.proc is not None
        try:
            os.truncate(self.dump_path, 0)
        except OSError:
            pass
        try:
            self.proc.send_signal(signal.SIGUSR1)
        except OSError:
            return []
        time.sleep(0.5)
        try:
            return parse_faulthandler_dump(self.dump_path.read_text(errors="replace"))
        except OSError:
            return []

    def _abort(self, case: dict[str, Any], kind: str, elapsed: float, peak: int, cpu: float) -> dict[str, Any]:
        frames = self._stack()
        self.kill()
        self.restarts += 1
        return {"argv": case["argv"], "aborted": kind, "wall_s": elapsed, "cpu_s": cpu, "peak_rss": peak,
                "stack": frames}  # fmt: skip

    def _dead(self, case: dict[str, Any], elapsed: float, peak: int) -> dict[str, Any]:
        rc = self.proc.poll() if self.proc is not None else None
        self.kill()
        self.restarts += 1
        return {"argv": case["argv"], "aborted": "worker died", "signal": rc, "wall_s": elapsed, "peak_rss": peak,
                "stack": []}  # fmt: skip


def run_subprocess_case(
    case: dict[str, Any], base: Path, time_budget: float, sigint_after: float | None = None
) -> dict[str, Any]:
    """Run one case as ``python -m smqtool ...`` (a real process); same result shape as the worker's.

    ``sigint_after`` [CPU s of the child]: send SIGINT once the child has used that much CPU.
    """
    root = Path(tempfile.mkdtemp(prefix="sub-", dir=base))
    for rel, spec in case.get("files", {}).items():
        _write_file(root / rel, spec)
    for rel in case.get("dirs", {}):
        (root / rel).mkdir(parents=True, exist_ok=True)
    for rel, mode in case.get("chmod", {}).items():
        os.chmod(root / rel, mode)
    (root / "cwd").mkdir(exist_ok=True)
    argv = [a.replace("{tmp}", str(root)) for a in case["argv"]]
    before = _snapshot(root)
    t0 = time.monotonic()
    proc = subprocess.Popen(
        [sys.executable, "-m", "smqtool", *argv], cwd=root / "cwd", env=child_env(), stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, preexec_fn=drop_dac_caps,
    )  # fmt: skip
    aborted = None
    try:
        if sigint_after is not None:  # CPU seconds of the child (imports done, work under way), not wall time
            while proc.poll() is None and _cpu_seconds(proc.pid) < sigint_after and time.monotonic() - t0 < 60:
                time.sleep(0.05)
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=time_budget)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        aborted = "timeout"
    wall = time.monotonic() - t0
    after = _snapshot(root)
    json_texts = {}
    for rel, meta in after["files"].items():
        if rel.endswith(".json") and before["files"].get(rel) != meta:
            json_texts[rel] = (root / rel).read_text(encoding="utf-8", errors="replace")
    _unlock(root)
    shutil.rmtree(root, ignore_errors=True)
    res: dict[str, Any] = {
        "argv": argv, "exit_code": proc.returncode, "stdout": out.decode("utf-8", "replace"),
        "stderr": err.decode("utf-8", "replace"), "exception": None, "warnings": [], "wall_s": wall,
        "cpu_s": None, "before": before, "after": after, "json_files": json_texts, "subprocess": True,
    }  # fmt: skip
    if aborted:
        res["aborted"] = aborted
        res["stack"] = []
    return res
