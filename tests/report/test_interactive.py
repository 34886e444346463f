"""The interactive 3-D views (plotly): what each view holds, and the pages and reports that carry them."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from smqtool.allocation import allocate_batch
from smqtool.cli import app
from smqtool.io.loader import load_design
from smqtool.report import interactive as iv
from smqtool.report.simulation.outputs import simulation_files
from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

runner = CliRunner()


@pytest.fixture(scope="module")
def s3q():
    p = load_design("s3q-prototype").platform
    return p, feasible_sets(p, directions=100, refine=1)


def _by_name(fig, name):
    return [t for t in fig.data if t.name == name]


def test_wrench_view_draws_both_sets_bounds_G_and_an_orbit_with_its_infeasible_samples(s3q):
    p, sets = s3q
    G = p.G()
    U = np.array([G, G + [0, 0, -5, 0, 0, 0], G + [300, 0, 0, 0, 0, 0]])  # the last one is far outside
    batch = allocate_batch(p, U)
    assert list(batch.feasible) == [True, True, False]
    fig = iv.wrench_view(sets, iv.allocation_orbit(p, np.array([0.0, 0.5, 1.0]), batch))
    meshes = [t for t in fig.data if t.type == "mesh3d"]
    assert len(meshes) == 4 and {t.scene for t in meshes} == {"scene", "scene2"}  # inner + outer, per set
    inner_force = next(t for t in meshes if t.scene == "scene" and t.name == "inner bound")
    assert len(inner_force.x) == len(sets.force.inner.vertices) and len(inner_force.i) == len(sets.force.inner.faces)
    g_force, g_moment = _by_name(fig, "G (hover)")
    assert (g_force.x[0], g_force.y[0], g_force.z[0]) == pytest.approx(tuple(G[:3]))
    assert (g_moment.x[0], g_moment.y[0], g_moment.z[0]) == pytest.approx(tuple(G[3:]))
    ok, bad = _by_name(fig, "wrench samples"), _by_name(fig, "infeasible samples")
    assert [len(t.x) for t in ok] == [2, 2] and [len(t.x) for t in bad] == [1, 1]
    assert bad[0].x[0] == pytest.approx(G[0] + 300) and bad[0].marker.symbol == "x"
    assert "t = 1.000 s" in bad[0].text[0] and "infeasible" in bad[0].text[0]
    assert re.search(r"t = 0\.500 s<br>utilisation [\d.]+%<br>limiting: q\d \((thrust|tilt)\)", ok[0].text[1])
    assert fig.layout.scene.zaxis.range[0] > fig.layout.scene.zaxis.range[1]  # D down the screen


def test_limiting_quadrotor_and_utilisation_are_the_largest_use():
    thrust = np.array([[0.2, 0.9, 0.1], [0.3, 0.1, 0.2]])
    tilt = np.array([[0.5, 0.1, 0.1], [0.1, 0.2, 0.95]])
    use, label = iv._limiting(thrust, tilt, ["a", "b", "c"])
    assert use.tolist() == [0.9, 0.95]
    assert label == ["limiting: b (thrust)", "limiting: c (tilt)"]


def test_a_flat_set_or_a_straight_path_still_gets_a_readable_box():
    line = np.array([[0.0, 0.0, -1.5], [1.0, 0.0, -1.5]])
    scene = iv._scene(["N", "E", "D"], line)
    spans = [abs(scene[f"{c}axis"]["range"][1] - scene[f"{c}axis"]["range"][0]) for c in "xyz"]
    assert min(spans) >= 0.2 * max(spans)
    assert scene["aspectmode"] == "manual" and max(scene["aspectratio"].values()) == 1.0


def test_compare_view_has_one_legend_toggle_per_design_across_both_scenes(s3q):
    _, sets = s3q
    s2q = feasible_sets(load_design("s2q-prototype").platform, directions=100, refine=1)
    fig = iv.compare_view(["A", "B"], [sets, s2q])
    groups = {}
    for t in fig.data:
        groups.setdefault(t.legendgroup, []).append(t)
    assert set(groups) == {"A", "B"}
    for traces in groups.values():
        assert {t.scene for t in traces} == {"scene", "scene2"}
        assert sum(bool(t.showlegend) for t in traces) == 1  # one entry, which hides or shows them all
    assert len({t.color for t in fig.data if t.legendgroup == "A"}) == 1
    assert fig.data[0].color != next(t.color for t in fig.data if t.legendgroup == "B")


def test_view_div_keeps_a_closing_script_tag_in_a_title_inside_its_json(s3q):
    _, sets = s3q
    div = iv.view_div(iv.wrench_view(sets, title="x</script><b>y"), "v")
    m = re.fullmatch(r'.*<script type="application/json" id="v-data">(.*)</script></div>', div, re.S)
    assert m is not None and "</script>" not in m.group(1)
    assert "</script>" in json.loads(m.group(1))["layout"]["title"]["text"].replace("&lt;", "<").replace("&gt;", ">")


def test_a_page_embeds_plotly_once_and_every_view(s3q):
    _, sets = s3q
    page = iv.html_page("t", [("one", iv.wrench_view(sets)), ("two", iv.wrench_view(sets))])
    assert page.count("plotly.js v") == 1 and page.count(f'class="{iv.VIEW_CLASS}"') == 2
    assert "https://" not in page.split("<body>")[1]  # nothing to fetch: the views work offline


def test_simulation_report_has_the_orbit_and_path_views_with_sets_and_the_path_without(synthetic, s3q):
    _, sets = s3q
    platform, res = synthetic(infeasible=(5,))
    with_sets = simulation_files(res, platform, sets)["report.html"]
    without = simulation_files(res, platform)["report.html"]
    assert with_sets.count(f'class="{iv.VIEW_CLASS}"') == 2 and without.count(f'class="{iv.VIEW_CLASS}"') == 1
    assert with_sets.count("plotly.js v") == 1
    assert "commanded wrench U_cmd(t)" in with_sets and "infeasible samples" in with_sets
    assert "flown path against the reference" in without


def test_simulation_orbit_marks_infeasible_steps_and_uses_tilt_over_joint_range(synthetic):
    platform, res = synthetic(infeasible=(3, 7))
    orbit = iv.simulation_orbit(platform, res)
    assert np.flatnonzero(~orbit.feasible).tolist() == [3, 7]
    s = res.series
    expect = np.maximum(s.thrust_use, s.tilt / platform.joint_range).max(axis=1)
    assert orbit.utilisation == pytest.approx(np.clip(expect, 0, 1))


def test_feasible_set_plot_format_html_writes_an_interactive_page(tmp_path):
    r = runner.invoke(app, ["feasible-set", "plot", "s3q-prototype", "--directions", "60", "--refine", "1",
                            "--format", "html", "--out", str(tmp_path)])  # fmt: skip
    assert r.exit_code == 0, r.output
    page = (tmp_path / "feasible-sets.html").read_text(encoding="utf-8")
    assert page.count(f'class="{iv.VIEW_CLASS}"') == 1 and '"type":"mesh3d"' in page
    named = tmp_path / "sets.html"
    r = runner.invoke(app, ["feasible-set", "plot", "s3q-prototype", "--directions", "60", "--out", str(named)])
    assert r.exit_code == 0 and named.is_file()


def test_feasible_set_plot_html_format_contradicting_the_file_name_exits_2(tmp_path):
    r = runner.invoke(app, ["feasible-set", "plot", "s3q-prototype", "--format", "html", "--out",
                            str(tmp_path / "x.png")])  # fmt: skip
    assert r.exit_code == 2 and "--format" in r.stderr and not (tmp_path / "x.png").exists()


def test_certify_out_writes_the_orbit_page_with_the_infeasible_samples(tmp_path):
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--samples", "120",
                            "--json", "--out", str(tmp_path)])  # fmt: skip
    assert r.exit_code == 1
    doc = json.loads(r.stdout)
    page = tmp_path / "s3q-hover-aggressive-orbit.html"
    assert doc["outputs"]["orbit_html"] == str(page)
    text = page.read_text(encoding="utf-8")
    assert "infeasible samples" in text and "limiting: q" in text and "NOT certified" in text


def test_compare_out_embeds_the_overlaid_sets(tmp_path):
    r = runner.invoke(app, ["compare", "s3q-prototype", "s2q-prototype", "--directions", "40", "--out",
                            str(tmp_path)])  # fmt: skip
    assert r.exit_code == 0, r.output
    page = (tmp_path / "compare.html").read_text(encoding="utf-8")
    assert page.count(f'class="{iv.VIEW_CLASS}"') == 1 and page.count("plotly.js v") == 1
    assert '"legendgroup":"s3q-prototype"' in page and '"legendgroup":"s2q-prototype"' in page


def test_a_long_orbit_is_drawn_decimated_keeping_every_infeasible_sample_and_says_so(s3q):
    p, sets = s3q
    m = 10_000
    feasible = np.ones(m, dtype=bool)
    feasible[[17, 5003, 9998]] = False  # none of them on the stride
    orbit = iv.WrenchOrbit(t=np.arange(m) / 500.0, U=np.tile(p.G(), (m, 1)), utilisation=np.full(m, 0.4),
                           feasible=feasible, label=("limiting: q1 (thrust)",) * m, name="orbit")  # fmt: skip
    fig = iv.wrench_view(sets, orbit)
    (bad, _) = _by_name(fig, "infeasible samples")
    assert sorted(float(t.split(" ")[2]) for t in bad.text) == pytest.approx([17 / 500, 5003 / 500, 9998 / 500])
    kept = len(_by_name(fig, "orbit")[0].x) + 3
    assert kept <= iv.ORBIT_POINTS + 3 and f"{kept:,} of 10,000 samples drawn" in fig.layout.title.text
