"""Every kind of report opened in headless Chromium: no JavaScript error, every 3-D view drawn, usable at 1280x800.

"Drawn" means: the view's screenshot is not blank (many non-background pixels, many colours), and
its pixels change when the cameras of its 3-D scenes turn (``Plotly.relayout``), which only a
WebGL scene that actually renders does. The harness is itself tested on deliberately broken pages:
a thrown exception, a ``console.error``, a page whose plotly.js is missing, a view that draws nothing.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from smqtool.report.interactive import VIEW_CLASS
from tests.browser.cdp import Browser
from tests.browser.conftest import COMMANDS

WIDTH = 1280
#: A report must open (its load event: the page readable) within this [s] (issue 24).
OPEN_BUDGET_S = 5.0
#: Every 3-D view of the run report drawn, scrolling to each in turn [s].
DRAW_BUDGET_S = 20.0
#: A run report's size limit [bytes] (issue 24).
RUN_REPORT_LIMIT = 10 * 1024 * 1024

_VIEWS = f"Array.from(document.querySelectorAll('.{VIEW_CLASS} > .smq-plot'))"
_DRAWN = "(d => !!(d._fullLayout && d.querySelector('canvas')))"
_FRAMES = "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))"
_CLIP = f"""(async () => {{ const d = {_VIEWS}[%d]; d.scrollIntoView({{block: 'center'}}); await {_FRAMES};
  const r = d.getBoundingClientRect();
  return {{x: r.left + window.scrollX, y: r.top + window.scrollY, width: r.width, height: r.height}}; }})()"""
_TURN = f"""(async () => {{ for (const d of {_VIEWS}) {{
  const u = {{}}; for (const s of d._fullLayout._subplots.gl3d) u[s + '.camera.eye'] = {{x: -1.9, y: 0.3, z: -1.1}};
  await Plotly.relayout(d, u); }} return await {_FRAMES}; }})()"""


def open_report(b: Browser, page: Path, views: bool = True) -> tuple[float, float]:
    """Load a page, then scroll to each view and wait until it has drawn (and two frames were painted).

    Returns
    -------
    tuple of float
        The wall time to the load event (the page readable; the views are drawn as they come into
        sight, just after) and to every view drawn, scrolling to each in turn, from the start [s].
    """
    import time

    t0 = time.perf_counter()
    b.errors.clear()
    b.open(page)
    loaded = time.perf_counter() - t0
    if views:
        b.wait_for(f"{_VIEWS}.length > 0")
        for k in range(b.evaluate(f"{_VIEWS}.length")):
            b.evaluate(f"{_VIEWS}[{k}].scrollIntoView({{block: 'center'}})")
            b.wait_for(f"{_DRAWN}({_VIEWS}[{k}])")
    b.evaluate(_FRAMES, await_promise=True)
    drawn = time.perf_counter() - t0
    b.evaluate("window.scrollTo(0, 0)")
    b.drain(0.3)
    return loaded, drawn


def view_shots(b: Browser) -> list[np.ndarray]:
    """A screenshot of each view, in page order, each scrolled into the viewport first."""
    return [b.screenshot(b.evaluate(_CLIP % k, await_promise=True)) for k in range(b.evaluate(f"{_VIEWS}.length"))]


def blank(img: np.ndarray) -> bool:
    """True when an image is (nearly) one colour: under 2 % of its pixels differ from the most common one."""
    flat = img.reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    return counts.max() > 0.98 * len(flat) or len(colours) < 16


def changed(a: np.ndarray, b: np.ndarray) -> float:
    """Fraction of pixels that differ between two screenshots of the same size."""
    return float(np.any(a != b, axis=2).mean()) if a.shape == b.shape else 1.0


@pytest.mark.parametrize("kind", list(COMMANDS))
def test_report_loads_draws_and_fits(kind, browser, reports):
    page, _ = reports[kind]
    loaded, drawn = open_report(browser, page)
    assert browser.errors == [], f"{kind}: JavaScript errors on load: {browser.errors}"
    print(f"{kind}: {page.stat().st_size / 1e6:.2f} MB, loaded in {loaded:.2f} s, every view drawn in {drawn:.2f} s")
    assert browser.evaluate("document.documentElement.scrollWidth") <= WIDTH, f"{kind}: wider than {WIDTH} px"
    before = view_shots(browser)
    assert before, f"{kind}: no 3-D view"
    shot_dir = os.environ.get("SMQTOOL_SCREENSHOT_DIR")
    if shot_dir:
        from PIL import Image

        Image.fromarray(before[0]).save(Path(shot_dir) / f"interactive-{kind}.png", optimize=True)
    browser.evaluate(_TURN, await_promise=True)
    after = view_shots(browser)
    for k, (a, b) in enumerate(zip(before, after, strict=True)):
        assert not blank(a), f"{kind}: view {k} is blank"
        assert changed(a, b) > 0.02, f"{kind}: view {k} did not change when its camera turned"
    browser.drain(0.2)
    assert browser.errors == [], f"{kind}: JavaScript errors after turning the camera: {browser.errors}"


def test_run_report_size_and_open_time(browser, reports):
    """Issue 24: a run report stays under 10 MB and opens in under 5 s (the figures are printed).

    "Opens": from navigating to the file to its load event, the page readable (static figures, tables,
    the plotly.js it embeds parsed). The 3-D views are drawn as they come into sight; scrolling to each
    in turn until every one has drawn is timed too, and must stay within DRAW_BUDGET_S (software WebGL
    on a shared 2-core machine: 5-8 s measured at load average 5).
    """
    page, cpu = reports["run"]
    size = page.stat().st_size
    loaded, drawn = open_report(browser, page)
    print(f"run report: {size / 1e6:.2f} MB, written in {cpu:.2f} s CPU; loaded in {loaded:.2f} s, "
          f"every view drawn in {drawn:.2f} s")  # fmt: skip
    assert size < RUN_REPORT_LIMIT
    assert loaded < OPEN_BUDGET_S
    assert drawn < DRAW_BUDGET_S


# The harness must see what it claims to: each of these pages is broken on purpose.


def test_harness_reports_a_thrown_exception_and_a_console_error(browser, tmp_path):
    page = tmp_path / "broken.html"
    page.write_text("<html><body><script>console.error('bad thing');</script>"
                    "<script>undefinedFunction();</script></body></html>")  # fmt: skip
    open_report(browser, page, views=False)
    assert any("undefinedFunction" in e for e in browser.errors), browser.errors
    assert any("bad thing" in e for e in browser.errors), browser.errors


def test_harness_reports_a_page_without_plotly(browser, reports, tmp_path):
    """The certify page with its inline plotly.js removed: Plotly is undefined, and no view appears."""
    text = reports["certify"][0].read_text(encoding="utf-8")
    start = text.index('<script type="text/javascript">/**')
    end = text.index("</script>", start) + len("</script>")
    page = tmp_path / "no-plotly.html"
    page.write_text(text[:start] + text[end:], encoding="utf-8")
    with pytest.raises(TimeoutError):
        browser.errors.clear()
        browser.open(page)
        browser.wait_for(f"{_VIEWS}.some({_DRAWN})", timeout=1.0)
    browser.drain(0.3)
    assert any("Plotly is not defined" in e for e in browser.errors), browser.errors


def test_harness_tells_a_blank_view_from_a_drawn_one(browser, reports, tmp_path):
    """A white view is blank; a drawn one is not."""
    page = tmp_path / "white.html"
    page.write_text(f'<html><body style="margin:0"><div class="{VIEW_CLASS}"><div class="smq-plot" '
                    'style="width:600px;height:400px;background:#fff"></div></div></body></html>')  # fmt: skip
    open_report(browser, page, views=False)
    (img,) = view_shots(browser)
    assert blank(img)
    open_report(browser, reports["feasible-set"][0])
    assert not blank(view_shots(browser)[0])
