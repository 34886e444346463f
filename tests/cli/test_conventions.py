"""CLI conventions (README "Exit codes"): one-line errors, exit codes 0/1/2/3/130, --out checked first,
strict JSON, quiet closed pipes, control characters escaped. In-process (CliRunner) and in real subprocesses."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest
from typer.testing import CliRunner

import smqtool.allocation
from smqtool.cli import app
from smqtool.errors import UndecidedError

runner = CliRunner()
SMQ = [sys.executable, "-m", "smqtool"]


def _strict_json(text: str):
    """Parse JSON, refusing NaN / Infinity / -Infinity (Python's json accepts them by default)."""

    def refuse(name: str):
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def _one_error_line(stderr: str, command: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith(f"error: {command}: "), stderr
    assert "Traceback" not in stderr and "Usage:" not in stderr and "Try " not in stderr
    return lines[0]


# ---- usage errors from the parser -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, command, words",
    [
        (["simulate"], "simulate", "Missing argument"),
        (["simulate", "s3q-prototype", "s3q-hover", "--no-such"], "simulate", "No such option: --no-such"),
        (["allocate", "s3q-prototype", "--wrench", "1", "2"], "allocate", "--wrench"),
        (["allocate", "s3q-prototype", "--wrench", "1", "2", "x", "4", "5", "6"], "allocate", "--wrench"),
        (["feasible-set", "plot", "s3q-prototype"], "feasible-set plot", "--out"),
        (["no-such-command"], "smqtool", "No such command"),
    ],
)
def test_usage_errors_are_one_line_exit_2(args, command, words):
    r = runner.invoke(app, args)
    assert r.exit_code == 2, r.output
    assert words in _one_error_line(r.stderr, command)
    assert r.stdout == ""


def test_usage_error_in_a_real_process_is_one_line_exit_2():
    p = subprocess.run([*SMQ, "simulate", "s3q-prototype"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert "Missing argument" in _one_error_line(p.stderr, "simulate") and p.stdout == ""


def test_help_and_version_still_exit_0():
    assert runner.invoke(app, ["simulate", "--help"]).exit_code == 0
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and r.stdout.startswith("smqtool ")


# ---- exit code 3: could not decide ------------------------------------------------------------------------------


def _undecided(*args, **kwargs):
    raise UndecidedError("the allocation solver stopped at its iteration limit")


def test_undecided_exits_3_distinct_from_bad_input(monkeypatch):
    monkeypatch.setattr(smqtool.allocation, "allocate", _undecided)
    r = runner.invoke(app, ["allocate", "s3q-prototype", "--hover", "--json"])
    assert r.exit_code == 3
    assert "could not decide" in _one_error_line(r.stderr, "allocate") and r.stdout == ""


def test_undecided_exits_3_in_a_real_process():
    code = (
        "import sys, smqtool.allocation\n"
        "from smqtool.errors import UndecidedError\n"
        "def boom(*a, **k):\n    raise UndecidedError('solver stalled')\n"
        "smqtool.allocation.allocate = boom\n"
        "from smqtool.cli import main\n"
        "sys.argv = ['smqtool', 'allocate', 's3q-prototype', '--hover']\n"
        "main()\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 3, p.stderr
    assert "solver stalled" in _one_error_line(p.stderr, "allocate")


# ---- --out checked before any work ------------------------------------------------------------------------------


def _out_cases(tmp_path):
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    return [
        (["simulate", "s3q-prototype", "s3q-hover", "--out", str(a_file)], "simulate", "not a folder"),
        (["simulate", "s3q-prototype", "s3q-hover", "--out", str(a_file / "sub" / "run")], "simulate", "not a folder"),
        (["run", "s3q-prototype", "s3q-hover", "--out", str(a_file)], "run", "not a folder"),
        (["feasible-set", "compute", "s3q-prototype", "--out", str(a_file)], "feasible-set compute", "not a folder"),
        (["feasible-set", "plot", "s3q-prototype", "--out", str(a_file)], "feasible-set plot", "not a folder"),
        (["feasible-set", "plot", "s3q-prototype", "--out", str(a_file / "figs")], "feasible-set plot", "not a folder"),
        (
            ["feasible-set", "plot", "s3q-prototype", "--out", str(a_file / "f.png")],
            "feasible-set plot",
            "not a folder",
        ),
    ]


def test_unusable_out_is_one_line_exit_2_and_nothing_is_written(tmp_path, monkeypatch):
    calls = []
    import smqtool.io.loader as loader

    real = loader.load_design
    monkeypatch.setattr(loader, "load_design", lambda *a, **k: calls.append(a) or real(*a, **k))
    for args, command, words in _out_cases(tmp_path):
        before = sorted(p.name for p in tmp_path.rglob("*"))
        r = runner.invoke(app, args)
        assert r.exit_code == 2, (args, r.output)
        assert words in _one_error_line(r.stderr, command) and "--out" in r.stderr
        assert sorted(p.name for p in tmp_path.rglob("*")) == before
    assert calls == []  # refused before the design was even read


def test_unusable_out_in_a_real_process(tmp_path):
    (tmp_path / "f").write_text("x")
    p = subprocess.run(
        [*SMQ, "simulate", "s3q-prototype", "s3q-hover", "--out", str(tmp_path / "f" / "deeper")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert p.returncode == 2
    assert "not a folder" in _one_error_line(p.stderr, "simulate")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["f"]


def test_nested_missing_out_folders_are_created(tmp_path):
    out = tmp_path / "x" / "y" / "z"
    r = runner.invoke(app, ["simulate", "s3q-prototype", "s3q-hover", "--duration", "0.2", "--no-sets",
                            "--out", str(out)])  # fmt: skip
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json", "report.html", "timeseries.csv"]
    assert sorted(p.name for p in (tmp_path / "x" / "y").iterdir()) == ["z"]  # no temporary folder left


# ---- strict JSON everywhere -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args",
    [
        ["check-design", "s2q-prototype", "--json"],
        ["check-design", "collinear-3q", "--json"],
        ["feasible-set", "compute", "s2q-prototype", "--json", "--directions", "64", "--refine", "1"],
        ["allocate", "collinear-3q", "--hover", "--json"],
        ["allocate", "s3q-prototype", "--wrench", "0", "0", "-500", "0", "0", "0", "--json"],
        ["certify-trajectory", "s3q-prototype", "s3q-rectangle-aggressive", "--json", "--time-scale"],
        ["simulate", "s3q-prototype", "s3q-hover", "--duration", "0.2", "--no-sets", "--json"],
    ],
)
def test_every_json_output_is_strict_json(args, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # --time-scale writes the retimed task into the working folder
    if args[0] == "simulate":
        args = [*args, "--out", str(tmp_path / "o")]
    r = runner.invoke(app, args)
    assert r.exit_code in (0, 1), r.output
    _strict_json(r.stdout)


def test_a_non_finite_number_never_reaches_stdout_as_nan(monkeypatch):
    from smqtool.cli import _common

    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0
    with pytest.raises(Exception, match="non-finite"):
        _common.print_json({"x": math.nan})


# ---- closed pipe --------------------------------------------------------------------------------------------------


def test_closed_pipe_exits_0_quietly():
    p = subprocess.Popen([*SMQ, "check-design", "s3q-prototype"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout is not None and p.stderr is not None
    p.stdout.close()  # the reader is gone before the first line (as `| head -0`)
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 0, err
    assert err == ""


def test_closed_pipe_after_the_first_line_exits_0_quietly():
    p = subprocess.Popen([*SMQ, "allocate", "s3q-prototype", "--hover", "--json"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)  # fmt: skip
    assert p.stdout is not None and p.stderr is not None
    assert p.stdout.readline().strip() == b"{"  # as `| head -1`
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 0 and err == ""


@pytest.mark.parametrize(
    "args",
    [
        ["check-design", "s3q-prototype"],  # rich tables, about 6 kB
        ["compare", "s3q-prototype", "s2q-prototype", "s4q-square", "--directions", "16", "--json"],  # 5.5 kB
    ],
)
def test_reader_gone_after_the_first_bytes_of_a_long_output_exits_0_quietly(args):
    """As ``smqtool ... | head -1`` with a pipe smaller than the output: later writes hit the closed pipe."""
    import fcntl
    import os

    r, w = os.pipe()
    fcntl.fcntl(w, 1031, 4096)  # F_SETPIPE_SZ: one page, so the output cannot all fit before the reader goes
    p = subprocess.Popen([*SMQ, *args], stdout=w, stderr=subprocess.PIPE)
    os.close(w)
    assert p.stderr is not None
    first = os.read(r, 64)  # the first bytes, as `head -1` would read
    os.close(r)
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 0, err
    assert first and err == ""  # no BrokenPipeError traceback, no "Exception ignored" line
    full = subprocess.run([*SMQ, *args], capture_output=True, timeout=120).stdout
    assert len(full) > 4096 + 64  # so the run above did write into the closed pipe


def test_broken_pipe_in_process_is_exit_0(monkeypatch):
    from smqtool.report.console import streams

    def gone(*a, **k):
        raise BrokenPipeError

    monkeypatch.setattr(streams, "dumps", gone)
    r = runner.invoke(app, ["allocate", "s3q-prototype", "--hover", "--json"])
    assert r.exit_code == 0 and r.stderr == ""


# ---- control characters -----------------------------------------------------------------------------------------


def test_control_characters_in_names_and_keys_are_escaped(tmp_path):
    bad = tmp_path / "d.yaml"
    bad.write_text('name: x\n"ma\\x1bss\\nkey": 1\n')
    for args in (["check-design", "no\nsuch\x1b[31m"], ["check-design", str(bad)]):
        r = runner.invoke(app, args)
        assert r.exit_code == 2, r.output
        line = _one_error_line(r.stderr, "check-design")
        assert "\x1b" not in line
    r = runner.invoke(app, ["check-design", str(bad)])
    assert "\\x1b" in r.stderr or "\\\\x1b" in r.stderr or "x1b" in r.stderr


def test_control_characters_escaped_in_a_real_process():
    p = subprocess.run([*SMQ, "allocate", "no\nsuch\tdesign", "--hover"], capture_output=True, text=True,
                       timeout=120)  # fmt: skip
    assert p.returncode == 2
    line = _one_error_line(p.stderr, "allocate")
    assert "\t" not in line and "no\\nsuch\\tdesign" in line


# ---- Ctrl-C -------------------------------------------------------------------------------------------------------


_LONG_RUN = ["simulate", "s3q-prototype", "s3q-rectangle", "--plant", "quadrotors", "--duration", "120"]


@pytest.fixture(scope="module")
def long_run_wall_s(tmp_path_factory) -> float:
    """Wall time of the uninterrupted run, measured here: the compiled loop made it a few seconds, so
    fixed delays would land after its end on a fast machine and before its start on a loaded one."""
    import time

    walls = []
    for _ in range(2):  # the first run may compile kernels: the second is what the interrupted runs take
        t0 = time.perf_counter()
        p = subprocess.run([*SMQ, *_LONG_RUN, "--out", str(tmp_path_factory.mktemp("full") / "run")],
                           capture_output=True, timeout=300)  # fmt: skip
        assert p.returncode == 0, p.stderr
        walls.append(time.perf_counter() - t0)
    return min(walls)


@pytest.mark.parametrize("fraction", [0.1, 0.3, 0.5])  # start-up and import, then the simulation (runs vary)
def test_sigint_exits_130_without_traceback_or_output(tmp_path, fraction, long_run_wall_s):
    import shutil
    import signal
    import time

    delay = fraction * long_run_wall_s
    for _ in range(4):  # a run that finished before the signal tested nothing: again, interrupted sooner
        out = tmp_path / "deep" / "run"
        p = subprocess.Popen([*SMQ, *_LONG_RUN, "--out", str(out)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)  # fmt: skip
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
        if (out / "report.html").is_file():  # finished before the signal (exit 0), or it came after the
            shutil.rmtree(tmp_path / "deep")  # complete output was in place (exit 130): nothing partial to test
            delay /= 2
            continue
        assert p.returncode == 130, err
        assert "Traceback" not in err and err.strip().splitlines()[-1] == "interrupted: no partial output was kept"
        assert list(tmp_path.iterdir()) == []  # no output folder, no parent, no temporary folder
        return
    pytest.fail(f"every run finished within {delay:.2f} s: nothing was interrupted")


def test_ctrl_c_after_the_command_finished_keeps_its_exit_code():
    """A Ctrl-C in the last moments (interpreter teardown, here an atexit hook) after the output was written:
    the process ends with the command's exit code, not killed by the signal, no traceback."""
    code = (
        "import atexit, os, signal, sys, time\n"
        "def late():\n    os.kill(os.getpid(), signal.SIGINT)\n    time.sleep(2)\n"
        "atexit.register(late)\n"
        "from smqtool.cli import main\n"
        "sys.argv = ['smqtool', 'allocate', 's3q-prototype', '--hover', '--json']\n"
        "main()\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr and "Exception ignored" not in p.stderr
    _strict_json(p.stdout)


def test_a_keyboard_interrupt_swallowed_by_a_native_callback_is_delivered_again_outside_the_hook():
    """numba's compiler swallows a KeyboardInterrupt raised in a native callback and hands it to
    sys.unraisablehook: the hook raises nothing itself (Python would print "Exception ignored in
    sys.unraisablehook") and the interrupt reaches ordinary code right after."""
    import signal
    import time
    import types

    from smqtool.cli._interrupt import Interrupt

    previous = Interrupt.install()
    try:
        Interrupt.hit = True  # the first Ctrl-C was seen, then swallowed
        info = types.SimpleNamespace(exc_type=KeyboardInterrupt, exc_value=KeyboardInterrupt(), exc_traceback=None,
                                     err_msg=None, object=None)  # fmt: skip
        Interrupt.unraisable(info)  # must return normally
        assert Interrupt.hit is False
        with pytest.raises(KeyboardInterrupt):
            t_end = time.monotonic() + 5.0
            while time.monotonic() < t_end:
                time.sleep(0.001)
        assert Interrupt.hit is True  # taken as the first Ctrl-C again, not as a second one
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
        sys.unraisablehook = sys.__unraisablehook__
        Interrupt.hit = Interrupt.reported = False


def test_an_error_raised_before_a_swallowed_interrupt_is_delivered_again_is_the_interrupt(capsys):
    """numba's compiler loses its machine code when the KeyboardInterrupt is swallowed in its callback, and
    raises RuntimeError when it then caches the kernel, before the interrupt is delivered again: exit 130,
    one line, no traceback, and no SIGINT left to arrive after the command returned."""
    import time
    import types

    from smqtool.cli._common import _run_guarded
    from smqtool.cli._interrupt import Interrupt

    def call():
        Interrupt.hit = True  # the first Ctrl-C was seen ...
        info = types.SimpleNamespace(exc_type=KeyboardInterrupt, exc_value=KeyboardInterrupt(), exc_traceback=None,
                                     err_msg=None, object=None)  # fmt: skip
        Interrupt.unraisable(info)  # ... then swallowed by the native callback
        raise RuntimeError("no compiled object yet for <Library 'control_period_1'>")

    assert _run_guarded(call, "simulate") == 130
    time.sleep(0.2)  # 10x the redelivery delay: a SIGINT still sent would end this test with KeyboardInterrupt
    err = capsys.readouterr().err
    assert err == "interrupted: no partial output was kept\n"
    Interrupt.hit = Interrupt.reported = False


def test_an_interrupted_command_s_frames_stay_alive_until_the_process_ends(capsys):
    """What the interrupted code held (after a Ctrl-C in numba's compiler: half-built llvmlite objects, whose
    destructors crash) is not freed when the boundary returns 130; the console script then ends at once."""
    import gc
    import weakref

    from smqtool.cli._common import _run_guarded
    from smqtool.cli._interrupt import Interrupt

    class Held:
        pass

    refs = []

    def call():
        obj = Held()
        refs.append(weakref.ref(obj))
        raise KeyboardInterrupt

    assert _run_guarded(call, "simulate") == 130
    gc.collect()
    assert refs[0]() is not None
    Interrupt.held.clear()
    gc.collect()
    assert refs[0]() is None  # the test itself: the object is freed once nothing holds the exception
    assert capsys.readouterr().err == "interrupted: no partial output was kept\n"
    Interrupt.hit = Interrupt.reported = False
