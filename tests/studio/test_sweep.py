"""Sweeps end to end: bad candidates are rows, Dask (2 worker processes) == serial, interrupt + resume == one run."""

import textwrap

import pytest

from smqtool.io.loader import load_design
from smqtool.io.sweep_table import read_table
from smqtool.parallel import open_backend
from smqtool.studio.spec import read_spec
from smqtool.studio.sweep import run_sweep

SWEEP = textwrap.dedent("""\
    name: mixed
    base: s3q-prototype
    require: [full-actuation, hover]
    frame_model: {hub_mass_kg: 0.15, arm_mass_kg_per_m: 0.35}
    parameters:
      polygon.n: {values: [3, 4]}
      polygon.circumradius_m: {values: [0.45, 0.6]}
      max_thrust_N: {values: [3.0, 11.8]}
      design.defaults.inertia[0]: {values: [0.0034, -1.0]}
    constraints:
      - max_payload_kg >= 1.2
    objectives:
      - minimize: mass_kg
      - maximize: max_torque_Nm.yaw
    best: 2
    """)


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    p = tmp_path_factory.mktemp("sweep") / "mixed.yaml"
    p.write_text(SWEEP)
    return read_spec(p)


@pytest.fixture(scope="module")
def serial(spec, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    with open_backend(0) as b:
        return out, run_sweep(spec, out, b)


def test_every_candidate_is_a_row_with_a_status(serial):
    out, o = serial
    head, rows = read_table(out / "results.csv")
    assert len(rows) == 16 and [int(r[0]) for r in rows] == list(range(16))
    status = {r[head.index("status")] for r in rows}
    assert status == {"ok", "cannot-hover", "bad-geometry"}
    bad = [r for r in rows if r[head.index("status")] == "bad-geometry"]
    assert len(bad) == 8 and all("defaults.inertia" in r[head.index("reason")] for r in bad)
    hover = [r for r in rows if r[head.index("status")] == "cannot-hover"]
    assert all(r[head.index("max_thrust_N")] == "3.0" for r in hover) and len(hover) == 4
    assert all(r[head.index("feasible")] == "false" for r in bad + hover)


def test_front_is_non_dominated_and_best_designs_load(serial, spec):
    out, o = serial
    rows = {r.index: r for r in o.rows}
    feas = [r for r in o.rows if r.feasible]
    assert feas and set(o.pareto) <= {r.index for r in feas}
    for i in o.pareto:
        a = rows[i].metrics
        for r in feas:
            b = r.metrics
            assert not (
                b["mass_kg"] <= a["mass_kg"]
                and b["max_torque_Nm.yaw"] >= a["max_torque_Nm.yaw"]
                and (b["mass_kg"] < a["mass_kg"] or b["max_torque_Nm.yaw"] > a["max_torque_Nm.yaw"])
            )
    head, prow = read_table(out / "pareto.csv")
    assert [int(r[0]) for r in prow] == list(o.pareto)
    assert len(o.best) == 2
    for idx, path in o.best:
        p = load_design(path).platform
        assert p.mbar == pytest.approx(rows[idx].metrics["mass_kg"], rel=1e-12)


def test_two_worker_local_cluster_gives_the_serial_table(serial, spec, tmp_path):
    out, _ = serial
    with open_backend(2) as b:
        assert b.client is not None and len(b.client.scheduler_info()["workers"]) == 2
        run_sweep(spec, tmp_path, b, chunk=1)
    assert (tmp_path / "results.csv").read_text() == (out / "results.csv").read_text()
    assert (tmp_path / "pareto.csv").read_text() == (out / "pareto.csv").read_text()


def test_interrupted_sweep_resumes_to_the_same_table(serial, spec, tmp_path):
    out, _ = serial
    seen = []

    def stop_after_5(done, total):
        seen.append(done)
        if done >= 5:
            raise KeyboardInterrupt

    with open_backend(0) as b, pytest.raises(KeyboardInterrupt):
        run_sweep(spec, tmp_path, b, progress=stop_after_5)
    head, partial = read_table(tmp_path / "results.csv")
    assert len(partial) == 5
    with (tmp_path / "results.csv").open("a") as f:
        f.write("7,torn-row-without-newline")  # a torn last line is ignored
    with open_backend(0) as b:
        o = run_sweep(spec, tmp_path, b)
    assert (o.resumed, o.evaluated) == (5, 11)
    assert (tmp_path / "results.csv").read_text() == (out / "results.csv").read_text()
    with open_backend(0) as b:  # a third run evaluates nothing
        assert run_sweep(spec, tmp_path, b).evaluated == 0


def test_rank_5_when_6_was_required(tmp_path):
    p = tmp_path / "bar.yaml"
    p.write_text(
        textwrap.dedent("""\
        name: bar
        base: collinear-3q
        require: [full-actuation]
        parameters:
          bar.n: {values: [3]}
          bar.spacing_m: {values: [0.7]}
        """)
    )
    with open_backend(0) as b:
        o = run_sweep(read_spec(p), tmp_path / "out", b)
    (row,) = o.rows
    assert row.status == "underactuated" and row.reason == "rank 5 when 6 was required (full-actuation)"
    assert not row.feasible and o.pareto == ()
