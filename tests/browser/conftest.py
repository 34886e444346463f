"""Fixtures of the browser tests: headless Chromium (skipped without it) and one report of each kind.

The reports are made by the commands themselves, from short runs (``--duration 1``, few
support directions), once per module. Set ``SMQTOOL_SCREENSHOT_DIR`` to a folder to have the
tests save one screenshot per report kind there (``interactive-<kind>.png``; the committed ones
in ``docs/img/`` are made so: ``SMQTOOL_SCREENSHOT_DIR=docs/img python -m pytest tests/browser``).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from tests.browser.cdp import Browser, find_chromium

#: Per report kind: the command line (``{out}`` is the output folder) and the page it writes, relative to it.
COMMANDS: dict[str, tuple[list[str], str]] = {
    "feasible-set": (["feasible-set", "plot", "s3q-prototype", "--directions", "200", "--refine", "2",
                      "--format", "html", "--out", "{out}"], "feasible-sets.html"),
    "certify": (["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--samples", "300",
                 "--out", "{out}"], "s3q-hover-aggressive-orbit.html"),
    "simulate": (["simulate", "s2q-prototype", "s2q-circle", "--duration", "1", "--out", "{out}"], "report.html"),
    "run": (["run", "s3q-prototype", "s3q-figure-eight", "--duration", "1", "--out", "{out}"], "report.html"),
    "compare": (["compare", "s3q-prototype", "s2q-prototype", "s4q-square", "--directions", "200",
                 "--out", "{out}"], "compare.html"),
}  # fmt: skip
#: Exit codes the commands above end with (certify: the aggressive task is not certified, on purpose:
#: its page then shows infeasible samples).
EXIT = {"certify": 1}


@pytest.fixture(scope="session")
def chromium() -> str:
    """The Chromium binary, or a skip with the reason."""
    path = find_chromium()
    if path is None:
        pytest.skip("no chromium or chromium-browser on PATH: the browser tests need headless Chromium "
                    "(Debian: apt-get install chromium; .ci/run installs it)")  # fmt: skip
    pytest.importorskip("websocket", reason="websocket-client (the test extra) drives Chromium's DevTools protocol")
    return path


@pytest.fixture(scope="module")
def browser(chromium: str) -> Iterator[Browser]:
    """One headless Chromium for the module's tests, 1280 x 800, warmed up (closed after them).

    The warm-up page creates a WebGL context, so that the software rasteriser's start (about 2 s on
    a loaded machine, once per browser) is not counted as the first report's opening time.
    """
    with Browser(chromium) as b:
        b.evaluate("document.createElement('canvas').getContext('webgl') !== null")
        yield b


@pytest.fixture(scope="module")
def reports(chromium: str, tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, float]]:
    """Every report kind, written by its command: kind -> (page, CPU time the command took [s])."""
    runner = CliRunner()
    out: dict[str, tuple[Path, float]] = {}
    for kind, (args, page) in COMMANDS.items():
        folder = tmp_path_factory.mktemp(kind)
        t0 = time.process_time()
        r = runner.invoke(app, [a.format(out=folder) for a in args])
        assert r.exit_code == EXIT.get(kind, 0), r.output
        out[kind] = (folder / page, time.process_time() - t0)
    return out
