"""design optimize: Deb's feasibility rules find a small feasible region from an infeasible start (issue 22)."""

import math
import textwrap

import numpy as np
import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.studio.de import deb_minimize

runner = CliRunner()


def _disc_keys(X):
    """min x + y on [0, 1]^2 subject to |(x, y) - (0.7, 0.7)| <= 0.1 (3.1 % of the box)."""
    keys = []
    for x, y in X:
        gap = max(0.0, math.hypot(x - 0.7, y - 0.7) - 0.1)
        keys.append((0 if gap == 0.0 else 1, gap, x + y))
    return keys


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_small_feasible_region_is_found_from_an_infeasible_start(seed):
    first = []
    res = deb_minimize(
        _disc_keys,
        [(0.0, 1.0), (0.0, 1.0)],
        [False, False],
        16,
        200,
        1e-6,
        seed,
        callback=lambda x, k: first.append(k),
    )
    best = 1.4 - 0.1 * math.sqrt(2)
    assert res.key[0] == 0 and res.key[1] == 0.0
    assert res.key[2] == pytest.approx(best, abs=1e-3)
    assert res.converged
    # with a constant penalty (the old scheme) this start is a flat landscape; here it is graded
    if first[0][0] != 0:
        assert first[-1][0] == 0


def test_initial_population_of_a_seed_can_be_all_infeasible():
    """The synthetic test above starts from an all-infeasible population for at least one seed."""
    starts = []
    for seed in range(4):
        keys: list = []
        deb_minimize(
            _disc_keys, [(0.0, 1.0)] * 2, [False] * 2, 16, 0, 1e-6, seed, callback=lambda x, k, out=keys: out.append(k)
        )
        starts.append(keys[0][0])
    assert any(t != 0 for t in starts)


def test_integer_coordinates_are_rounded_and_stay_in_bounds():
    seen = []

    def keys(X):
        seen.extend(X.tolist())
        return [(0, 0.0, float((x - 4.2) ** 2 + (y - 0.3) ** 2)) for x, y in X]

    res = deb_minimize(keys, [(3.0, 6.0), (0.0, 1.0)], [True, False], 16, 30, 1e-9, 0)
    assert all(v[0] == round(v[0]) and 3 <= v[0] <= 6 and 0 <= v[1] <= 1 for v in seen)
    assert res.x[0] == 4.0 and abs(res.x[1] - 0.3) < 1e-2


PAYLOAD_265 = textwrap.dedent("""\
    name: p265
    base: s3q-prototype
    frame_model: {hub_mass_kg: 0.15, arm_mass_kg_per_m: 0.35}
    parameters:
      polygon.n: {bounds: [3, 6]}
      polygon.circumradius_m: {bounds: [0.3, 0.8]}
    constraints:
      - max_payload_kg >= 2.65
    objectives:
      - minimize: mass_kg
    optimizer: {seed: SEED, maxiter: 20, popsize: 6}
    """)


@pytest.mark.parametrize("seed", [0, 3])
def test_payload_265_problem_is_solved(tmp_path, seed):
    """Only n = 6 with R below about 0.39 m carries 2.65 kg: ~3 % of the box. Seed 0 is the issue's case: the
    constant 1e6 penalty (scipy's DE) stopped "after 1 generations, 32 evaluations" with exit 1 (issue 22). With
    seed 3 no member of the first population is feasible: the graded violation leads the search there."""
    f = tmp_path / "p.yaml"
    f.write_text(PAYLOAD_265.replace("SEED", str(seed)))
    out = tmp_path / "o"
    r = runner.invoke(app, ["design", "optimize", str(f), "--out", str(out), "--workers", "0"])
    assert r.exit_code == 0, r.output
    assert "meets every constraint" in r.output
    head, *rows = (out / "history.csv").read_text().splitlines()
    assert head == "generation,evaluations,feasible,mass_kg,violation,polygon.n,polygon.circumradius_m"
    cells = [row.split(",") for row in rows]
    if seed == 3:
        assert cells[0][2] == "false"  # the initial population has no feasible member
    viol = [float(c[4]) for c in cells]
    assert viol == sorted(viol, reverse=True)  # the best member's violation never grows
    from smqtool.io.loader import load_design
    from smqtool.wrenchset.assessment import assess_design

    d = load_design(out / "p265-optimum.yaml")
    assert len(d.platform.quadrotors) == 6
    figs = assess_design(d).figures()
    assert figs["max_payload_kg"] >= 2.65
    assert figs["mass_kg"] == pytest.approx(4.38, abs=0.01)  # 6 x 0.6 + 0.15 + 0.35 x 6 x 0.3
    assert np.isfinite(figs["mass_kg"])
