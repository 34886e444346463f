"""The README is a front door (<= 250 lines, the two commands unchanged) and nothing left it unseen.

``old_readme.md`` is the README as it was before it moved into ``docs/`` (``git show
HEAD:README.md`` at commit time). Every measured number of it (a number with a decimal point, or
with a unit after it) must still appear in README.md or a page under ``docs/``.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OLD = Path(__file__).with_name("old_readme.md")

INSTALL_RUN = (
    "python3 -m venv .venv && . .venv/bin/activate && pip install . && "
    "smqtool run s3q-prototype s3q-rectangle --scenario s3q-rectangle-lab"
)
INSTALL_TEST = 'python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[test]" && python -m pytest'

#: A number with a decimal point, or an integer followed by a unit.
UNITS = r"(?:s|ms|us|µs|min|h|kg|g|N|Nm|N m|m|cm|mm|m/s|m/s\^2|Hz|kHz|deg|°|%|MB|kB|x|×|rad|dpi)"
MEASURED = re.compile(rf"(?<![\w.])(?:\d+\.\d+(?:e[-+]?\d+)?|\d+\s?{UNITS}(?![\w/]))")


def _docs_text() -> str:
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    return "\n".join(p.read_text(encoding="utf-8") for p in pages)


def _numbers(text: str) -> set[str]:
    return {m.group(0) for m in MEASURED.finditer(text)}


def test_readme_is_short() -> None:
    n = len((ROOT / "README.md").read_text(encoding="utf-8").splitlines())
    assert n <= 250, f"README.md has {n} lines"


def test_the_two_commands_are_unchanged() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert INSTALL_RUN in OLD.read_text(encoding="utf-8")
    assert INSTALL_RUN in readme
    assert INSTALL_TEST in readme
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert INSTALL_TEST in ci, ".ci/run no longer runs the README's test command"


#: Numbers of the old README that changed since because the product changed, each with the reason
#: (the page that now holds the new figure says what it is).
REMEASURED = {
    "8.333": "yaw torque of the sweep's best design: candidate 15, not 17, since the Pareto tie rule (docs/design.md)",
    "2.243": "certified margin bound of that design, 5.716 for candidate 15 (docs/design.md)",
    "10 deg": "the sweep example's answer no longer names a tilt: the three tilts tie (docs/design.md)",
    "20 deg": "the sweep example's answer no longer names a tilt: the three tilts tie (docs/design.md)",
    "0.300378": "design optimize's optimum, re-run with the Deb's-rules optimiser: 0.300713 (docs/design.md)",
    "14.9912": "design optimize's optimum, re-run with the Deb's-rules optimiser: 12.6614 (docs/design.md)",
}
#: Lines of the old README rewritten since because the behaviour they describe changed.
REWRITTEN = {
    "`--workers N` (default: the machine's cores) starts a local cluster of N worker",  # automatic backend
    # the outputs of compare --out and certify-trajectory --out gained their interactive 3-D views
    "| `--out DIR` | write `compare.html` (the table, one bar chart per figure, the force and moment sets of all "
    "designs on shared axes), `compare.json`, `bar-<figure>.png` and `sets.png` into DIR (atomic writes); the command "
    "lists every file it writes, and `outputs` in `--json` has `html`, `json`, `sets` and one `bar <row key>` per "
    "chart |",
    "| `--out DIR` | write `<task>-certify.csv`, `<task>-utilisation.png` and `<task>-orbit.png` into DIR (all or "
    "none, atomically) |",
    # compare's rows took the sweeps' names and defaults (one design-metrics path, issue 23)
    "| `--directions N` | support directions per set for the feasible-set volumes (8 to 50000, default 400; 2 "
    "refinement rounds) |",
    "| `force_set_volume_N3`, `moment_set_volume_Nm3` (volume of the inner polytope of U_f, U_tau, a certified lower "
    "bound of the volume; `null` with a note for a flat set) | larger |",
    "| `task.<task>.certified` | larger (yes beats no) |",
    "| `task.<task>.alpha` (smallest certified uniform time scale; 0 = any speed) | smaller |",
    "| `task.<task>.time_optimal_duration_s` (duration of the time-optimal retiming with the default safety margin "
    "0.1; `null` with a note for a task without a path, e.g. hover) | smaller |",
}


def test_no_measured_number_is_lost() -> None:
    old = _numbers(OLD.read_text(encoding="utf-8"))
    assert len(old) > 200, "the fixture or the pattern is broken"
    now = _numbers(_docs_text())
    lost = sorted(old - now - set(REMEASURED))
    assert not lost, f"numbers of the old README found nowhere in README.md or docs/: {lost[:40]}"


def test_the_pattern_finds_numbers() -> None:
    assert _numbers("took 15.7 s, 0.54 s wall, 400 Hz, 3 cores, 10 MB, id 12") == {"15.7", "0.54", "400 Hz", "10 MB"}


def test_every_figure_is_shown() -> None:
    text = _docs_text()
    img = ROOT / "docs" / "img"
    unused = sorted(
        p.name for p in img.iterdir() if p.suffix in {".png", ".svg", ".jpg", ".gif"} and p.name not in text
    )
    assert not unused, f"figures in docs/img referenced from no page: {unused}"


def test_old_readme_tables_and_json_keys_moved() -> None:
    """Every table row and every code line of the old README is still somewhere (moved whole)."""
    old = OLD.read_text(encoding="utf-8").splitlines()
    text = _docs_text()
    rows = [ln for ln in old if ln.startswith("| ") or ln.startswith("`") and "` " in ln]
    missing = [ln for ln in rows if ln.replace("](docs/", "](") not in text and ln not in REWRITTEN]
    assert not missing, f"lines of the old README found nowhere: {missing[:10]}"
