"""Robust and fault metrics in sweeps (issue 19, item 5): the same figures as check-design, and the bundled sweep."""

from __future__ import annotations

import pytest

from smqtool.errors import DesignError
from smqtool.io import load_design
from smqtool.io.locate import sweeps_dir
from smqtool.io.sweep_table import read_table
from smqtool.parallel import open_backend
from smqtool.robust import analyse_faults
from smqtool.robust.figures import robust_capability
from smqtool.robust.uncertainty_file import load_uncertainty
from smqtool.studio.spec import read_spec
from smqtool.studio.sweep import run_sweep

ROBUST = """name: robust-small
base: s3q-prototype
uncertainty: s3q-payload-1kg
parameters:
  polygon.n: {values: [5, 6]}
  polygon.circumradius_m: {values: [0.5]}
metrics:
  - robust.max_payload_kg
  - robust.hover_margin
  - faults.hover_margin.min
  - fault_tolerant
  - tasks.s3q-rectangle.robust_certified
objectives:
  - minimize: mass_kg
  - maximize: robust.max_payload_kg
best: 2
"""


def test_robust_metrics_need_an_uncertainty_file(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(ROBUST.replace("uncertainty: s3q-payload-1kg\n", ""))
    with pytest.raises(DesignError) as e:
        read_spec(p)
    assert e.value.field == "metrics[0]" and "uncertainty" in e.value.problem


def test_a_sweep_records_the_robust_figures_of_check_design(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(ROBUST)
    spec = read_spec(p)
    with open_backend(0) as b:
        outcome = run_sweep(spec, tmp_path / "out", b)
    head, rows = read_table(tmp_path / "out" / "results.csv")
    by_index = {int(r[0]): dict(zip(head, r, strict=True)) for r in rows}
    u = load_uncertainty("s3q-payload-1kg")
    assert len(outcome.best) == 2
    for index, path in outcome.best:  # each best design file, through check-design's own library calls
        row = by_index[index]
        platform = load_design(path).platform
        rob = robust_capability(platform, u).to_dict()
        assert float(row["robust.max_payload_kg"]) == pytest.approx(rob["max_payload_kg"], rel=1e-9)
        assert float(row["robust.hover_margin"]) == pytest.approx(rob["hover_margin"], rel=1e-9)
        fa = analyse_faults(platform, 1)
        assert row["fault_tolerant"] == ("true" if fa.fault_tolerant else "false")
        assert float(row["faults.hover_margin.min"]) == pytest.approx(fa.worst()["hover_margin"]["min"], rel=1e-9)
        assert row["tasks.s3q-rectangle.robust_certified"] in ("true", "false")


def test_the_bundled_fault_tolerant_sweep_finds_the_octagon(tmp_path):
    spec = read_spec(sweeps_dir() / "polygon-fault-tolerant.yaml")
    with open_backend(0) as b:
        outcome = run_sweep(spec, tmp_path, b)
    ((index, path),) = outcome.best
    p = load_design(path).platform
    fa = analyse_faults(p, 1)
    assert p.n == 8 and fa.fault_tolerant and fa.worst()["max_payload_kg"]["min"] >= 1.0
    # and no lighter candidate qualifies: every candidate of smaller mass fails a constraint
    head, rows = read_table(tmp_path / "results.csv")
    mass = head.index("mass_kg")
    feasible = head.index("feasible")
    assert all(r[feasible] != "true" for r in rows if r[mass] and float(r[mass]) < p.mbar - 1e-9)
