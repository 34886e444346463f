"""Cold and warm times of the README's first command, from a fresh clone with an empty numba cache.

For each source tree (the repository's HEAD, cloned with ``git clone``, a copy of the
working tree, uncommitted changes included, or a clone checked out at a given commit, such
as an earlier release for a same-run comparison) the script

1. makes a fresh virtual environment in a temporary folder and runs ``pip install .`` in
   the tree (the README's first command);
2. runs ``smqtool run s3q-prototype s3q-rectangle --scenario s3q-rectangle-lab`` in an
   empty folder: once cold (the installed package has no numba cache yet, and
   ``NUMBA_CACHE_DIR`` points at a new empty folder), then twice warm;
3. runs ``smqtool check-design s3q-prototype`` twice (warm);

and prints wall time and CPU time (user + system of the child, from ``getrusage``) of
every run, the machine's load average, and whether the cold run printed the compile
notice. With ``--json PATH`` the figures are also written as JSON.

Install modes:

- ``--install reuse`` (default, fast, no download): the new environment sees the
  dependencies of the environment running this script through a ``.pth`` file (a
  folder of links to its site-packages, without smqtool itself), so ``pip install .``
  only builds and installs smqtool. The numba compile work is the same as after a full
  install (same numba, same kernels).
- ``--install full``: plain ``pip install .`` into an empty environment (downloads or
  reads every dependency from the configured index).
- ``--install none``: no clone and no environment; run the ``smqtool`` of this
  environment with an empty ``NUMBA_CACHE_DIR`` (fastest; measures the current code as
  installed, e.g. an editable install of the working tree).

Usage::

    python scripts/bench_first_run.py                      # HEAD and working tree, reuse mode
    python scripts/bench_first_run.py --trees worktree --install none
    python scripts/bench_first_run.py --trees head --install full --json bench.json
    python scripts/bench_first_run.py --trees 50b5992,worktree       # against an earlier release
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUN = ["run", "s3q-prototype", "s3q-rectangle", "--scenario", "s3q-rectangle-lab"]
CHECK = ["check-design", "s3q-prototype"]
NOTICE = "compiling kernels, first run only"
#: Copied from a working tree: everything but these (virtual environments, caches, outputs, git data).
IGNORE = (".git", ".venv", "venv", "__pycache__", "*.pyc", "*.nbi", "*.nbc", ".mypy_cache", ".ruff_cache",
          ".pytest_cache", ".hypothesis", "smqtool-out", "build", "dist", "*.egg-info")  # fmt: skip


@dataclass
class Timing:
    """One command run: wall and CPU time [s], exit code, whether stderr had the compile notice."""

    label: str
    wall_s: float
    cpu_s: float
    exit_code: int
    notice: bool


@dataclass
class TreeResult:
    """Every run on one source tree, and the load average [1, 5, 15 min] before and after."""

    tree: str
    install: str
    install_s: float
    runs: list[Timing] = field(default_factory=list)
    load_before: tuple[float, ...] = ()
    load_after: tuple[float, ...] = ()


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def timed(label: str, argv: list[str], cwd: Path, env: dict[str, str]) -> Timing:
    """Run ``argv`` in ``cwd`` and time it (wall: perf_counter; CPU: getrusage of the children)."""
    cpu0, t0 = _children_cpu(), time.perf_counter()
    proc = subprocess.run(argv, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
    if proc.returncode != 0:
        sys.stderr.write(f"[{label}] exit {proc.returncode}: {proc.stderr.strip()[-2000:]}\n")
    return Timing(label, wall, cpu, proc.returncode, NOTICE in proc.stderr)


def _deps_folder(dest: Path) -> Path:
    """A folder of links to this environment's site-packages entries, smqtool's own excluded."""
    site = Path(sysconfig.get_paths()["purelib"])
    dest.mkdir(parents=True)
    for entry in site.iterdir():
        low = entry.name.lower()
        if low.startswith(("smqtool", "_smqtool", "__editable__", "_editable_impl_smqtool")) or low.endswith(".pth"):
            continue
        (dest / entry.name).symlink_to(entry)
    return dest


def make_tree(kind: str, work: Path) -> Path:
    """A fresh source tree: ``head`` (``git clone`` of the repository), ``worktree`` (a copy of it), or
    any other name as a commit (a clone checked out at it, e.g. an earlier release)."""
    dest = work / f"src-{kind}"
    if kind != "worktree":
        subprocess.run(["git", "clone", "--quiet", str(ROOT), str(dest)], check=True)
        if kind != "head":
            subprocess.run(["git", "-C", str(dest), "checkout", "--quiet", kind], check=True)
    else:
        shutil.copytree(ROOT, dest, ignore=shutil.ignore_patterns(*IGNORE), symlinks=True)
    return dest


def install(tree: Path, mode: str, work: Path) -> tuple[Path, float]:
    """Make a virtual environment and ``pip install .`` the tree; returns (bin folder, seconds)."""
    venv = work / f"venv-{tree.name}"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    if mode == "reuse":
        vsite = subprocess.run(
            [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            check=True, capture_output=True, text=True,
        ).stdout.strip()  # fmt: skip
        deps = _deps_folder(work / f"deps-{tree.name}")
        Path(vsite, "_bench_deps.pth").write_text(f"{deps}\n", encoding="utf-8")
    pip = subprocess.run([str(py), "-m", "pip", "install", "--quiet", "."], cwd=tree, capture_output=True, text=True)
    if pip.returncode != 0:  # pip's output only when it failed (its warnings about the index are noise here)
        sys.stderr.write(pip.stdout + pip.stderr)
        raise subprocess.CalledProcessError(pip.returncode, pip.args)
    return venv / "bin", time.perf_counter() - t0


def bench_tree(kind: str, mode: str, work: Path) -> TreeResult:
    """Cold run, two warm runs and two warm check-design runs on one tree (module docstring)."""
    env = dict(os.environ, MPLBACKEND="Agg", NUMBA_CACHE_DIR=str(work / f"numba-cache-{kind}"))
    env.pop("PYTHONPATH", None)
    if mode == "none":
        exe, took = [shutil.which("smqtool") or "smqtool"], 0.0
    else:
        bindir, took = install(make_tree(kind, work), mode, work)
        exe = [str(bindir / "smqtool")]
        env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
        env.pop("VIRTUAL_ENV", None)
    res = TreeResult(kind, mode, took, load_before=os.getloadavg())
    for label, args in (("run cold", RUN), ("run warm 1", RUN), ("run warm 2", RUN),
                        ("check-design warm 1", CHECK), ("check-design warm 2", CHECK)):  # fmt: skip
        cwd = Path(tempfile.mkdtemp(prefix="run-", dir=work))
        res.runs.append(timed(label, exe + args, cwd, env))
    res.load_after = os.getloadavg()
    return res


def report(results: list[TreeResult]) -> str:
    """The figures as a text table."""
    lines = [f"{'tree':<9} {'run':<20} {'wall [s]':>9} {'CPU [s]':>8} {'exit':>4}  notice"]
    for r in results:
        for t in r.runs:
            lines.append(f"{r.tree:<9} {t.label:<20} {t.wall_s:9.2f} {t.cpu_s:8.2f} {t.exit_code:4d}  {t.notice}")
        lb, la = (" ".join(f"{x:.2f}" for x in v) for v in (r.load_before, r.load_after))
        lines.append(f"{r.tree:<9} install {r.install} {r.install_s:.1f} s; load average {lb} -> {la}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trees", default="head,worktree",
                    help="comma-separated: head, worktree or a commit (default head,worktree)")  # fmt: skip
    ap.add_argument("--install", choices=("reuse", "full", "none"), default="reuse", help="see the module docstring")
    ap.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder (printed)")
    a = ap.parse_args(argv)
    trees = [t.strip() for t in a.trees.split(",") if t.strip()]
    if not trees or any(not t.replace("-", "").replace(".", "").isalnum() for t in trees):
        ap.error("--trees takes head, worktree and/or commits (names of letters, digits, '-', '.')")
    if a.install == "none" and len(trees) > 1:
        ap.error("--install none measures the installed smqtool: give one tree name, as a label")
    work = Path(tempfile.mkdtemp(prefix="smqtool-bench-"))
    try:
        results = [bench_tree(t, a.install, work) for t in trees]
    finally:
        if a.keep:
            print(f"kept {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    print(report(results))
    if a.json:
        a.json.write_text(json.dumps([asdict(r) for r in results], indent=2) + "\n", encoding="utf-8")
    return 0 if all(t.exit_code == 0 for r in results for t in r.runs) else 1


if __name__ == "__main__":
    sys.exit(main())
