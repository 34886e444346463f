"""The compile notice: one line at the first numba compilation, a progress line on a terminal, none on a cache hit."""

from __future__ import annotations

import io
import os
import subprocess
import sys
import textwrap
import time

import pytest

from smqtool import _jit
from smqtool._jit import NOTICE, CompileNotice


def test_one_notice_line_for_nested_and_repeated_compilations():
    out = io.StringIO()
    n = CompileNotice(out, interactive=False)
    for _ in range(3):  # three kernels, each compiling a callee
        n.start()
        n.start()
        n.end()
        n.end()
    assert out.getvalue() == NOTICE + "\n"
    assert n.depth == 0


def test_elapsed_time_line_on_a_terminal_is_erased_when_compiling_stops(monkeypatch):
    monkeypatch.setattr(_jit, "TICK", 0.01)
    out = io.StringIO()
    n = CompileNotice(out, interactive=True)
    n.start()
    deadline = time.monotonic() + 5.0
    while "compiling kernels: " not in out.getvalue() and time.monotonic() < deadline:
        time.sleep(0.01)
    n.end()
    text = out.getvalue()
    assert text.startswith(NOTICE + "\n")
    assert "\r  compiling kernels: " in text
    assert text.endswith("\r\x1b[K")  # the line is erased: the command's own output starts clean
    time.sleep(0.05)
    assert out.getvalue() == text  # nothing more once compiling stopped


_KERNEL = """
import numba

@numba.njit(cache=True)
def twice(x):
    return 2.0 * x
"""

_MAIN = """
import sys
from smqtool._jit import install_compile_notice
install_compile_notice()          # before numba is imported: registered by the post-import hook
assert "numba" not in sys.modules
import kernel_mod
print(kernel_mod.twice(1.5))
"""


@pytest.mark.slow
def test_real_compilation_prints_the_notice_once_and_a_cache_hit_prints_nothing(tmp_path):
    (tmp_path / "kernel_mod.py").write_text(textwrap.dedent(_KERNEL), encoding="utf-8")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), env.get("PYTHONPATH", "")])

    def run() -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-c", _MAIN], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
        )

    cold = run()
    assert cold.returncode == 0, cold.stderr
    assert cold.stdout.strip() == "3.0"  # stdout untouched
    assert cold.stderr.count(NOTICE) == 1, cold.stderr
    warm = run()  # loaded from numba's cache: no compilation event, no notice
    assert warm.returncode == 0, warm.stderr
    assert NOTICE not in warm.stderr, warm.stderr


@pytest.mark.slow
def test_the_command_line_prints_the_notice_on_a_cold_cache_only(tmp_path):
    """The real entry point, cold then warm; SMQTOOL_COMPILE_NOTICE=0 (the suite's setting) silences it."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), SMQTOOL_COMPILE_NOTICE="1")
    cmd = [sys.executable, "-m", "smqtool", "allocate", "s2q-prototype", "--hover", "--solver", "closed-form", "--json"]

    def run(**extra: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(cmd, cwd=tmp_path, env={**env, **extra}, capture_output=True, text=True, timeout=600)

    quiet = run(SMQTOOL_COMPILE_NOTICE="0", NUMBA_CACHE_DIR=str(tmp_path / "cache0"))
    assert quiet.returncode == 0, quiet.stderr
    assert NOTICE not in quiet.stderr
    cold = run()
    assert cold.returncode == 0, cold.stderr
    assert cold.stderr.count(NOTICE) == 1, cold.stderr
    assert cold.stdout.lstrip().startswith("{")  # --json stdout untouched
    warm = run()
    assert warm.returncode == 0 and NOTICE not in warm.stderr, warm.stderr


@pytest.mark.parametrize(("user", "expected"), [(None, _jit.OPT_LEVEL), ("2", "2")])
def test_the_command_line_sets_numba_llvm_level_1_unless_the_user_chose_one(user, expected):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_OPT"}
    if user is not None:
        env["NUMBA_OPT"] = user
    code = (
        "import os, sys, smqtool.__main__ as m; sys.argv = ['smqtool', '--help']\n"
        "try:\n    m.run()\nexcept SystemExit:\n    pass\n"
        "import numba\nprint(os.environ['NUMBA_OPT'], int(numba.config.OPT))"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    level, seen = out.stdout.split()[-2:]
    assert level == expected
    assert seen == expected  # the level numba itself uses


def test_importing_smqtool_leaves_numba_settings_alone():
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_OPT"}
    code = "import os, smqtool, smqtool.wrenchset.rays, numba\n"
    code += "print(os.environ.get('NUMBA_OPT'), int(numba.config.OPT))"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    level, seen = out.stdout.split()
    assert level == "None" and seen == "3"  # numba's own default, untouched


def test_numba_imported_first_keeps_its_own_level(monkeypatch):
    import numba  # noqa: F401  (already imported when the suite has compiled a kernel)

    monkeypatch.delenv("NUMBA_OPT", raising=False)
    assert _jit.prefer_fast_compile() is False
    assert "NUMBA_OPT" not in os.environ
