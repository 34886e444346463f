"""Wrench CSV reader and polytope export (meshes, tables, atomic writes)."""

import json

import numpy as np
import pytest
import trimesh

from smqtool.errors import ArgumentError, TaskError
from smqtool.io import load_design
from smqtool.wrenchset.polytopes import export as export_mod
from smqtool.wrenchset.polytopes.export import export_sets
from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets
from smqtool.wrenchset.wrench_file import load_wrench_csv


@pytest.fixture(scope="module")
def s2q_sets():
    return feasible_sets(load_design("s2q-prototype").platform, directions=120)


def test_reads_header_comments_and_rows(tmp_path):
    f = tmp_path / "w.csv"
    f.write_text(
        "# a comment\nt,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3\n\n0,0,0,-15,0,0,0\n0.1, 1, 2, -14, 0.1, 0.2, 0.3\n"
    )
    w = load_wrench_csv(f)
    assert w.t.tolist() == [0.0, 0.1]
    assert w.U.shape == (2, 6) and w.U[1].tolist() == [1, 2, -14, 0.1, 0.2, 0.3]


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("0,0,0,-15,0,0,0\n1,0,abc,-15,0,0,0\n", "line 2, column u_f2: not a number"),
        ("0,0,0,-15,0,0\n", "line 1: expected 7 columns"),
        ("0,0,0,-15,0,0,nan\n", "line 1, column u_tau3: not finite"),
        ("# only a comment\n", "no wrench samples"),
        ("t,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3\nt,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3\n", "line 2, column t"),
    ],
)
def test_bad_wrench_files_name_file_line_and_column(tmp_path, text, where):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(TaskError) as exc:
        load_wrench_csv(f)
    msg = str(exc.value)
    assert msg.startswith(str(f)) and where in msg and "\n" not in msg


@pytest.mark.parametrize("fmt", ["stl", "ply", "obj", "glb"])
def test_meshes_round_trip(tmp_path, s2q_sets, fmt):
    files = export_sets(s2q_sets, tmp_path, mesh_format=fmt, table_format="csv")
    mesh_files = [f for f in files if f.suffix == f".{fmt}"]
    assert len(mesh_files) == 4  # force and (planar) moment, inner and outer
    for f in mesh_files:
        m = trimesh.load(f, file_type=fmt, force="mesh")
        block, kind = f.stem.split("-")[-2:]
        poly = getattr(s2q_sets.set(block), kind)
        assert len(m.faces) == len(poly.faces)
        assert np.allclose(m.bounds, [poly.vertices.min(axis=0), poly.vertices.max(axis=0)], atol=1e-4)
    assert not list(tmp_path.glob(".*part*"))


def test_csv_and_json_tables(tmp_path, s2q_sets):
    export_sets(s2q_sets, tmp_path / "c", table_format="csv")
    v = np.loadtxt(tmp_path / "c" / "s2q-prototype-force-outer-vertices.csv", delimiter=",", skiprows=1)
    h = np.loadtxt(tmp_path / "c" / "s2q-prototype-force-outer-halfspaces.csv", delimiter=",", skiprows=1)
    assert np.allclose(v, s2q_sets.force.outer.vertices, rtol=1e-10, atol=1e-9)
    assert np.allclose(h, s2q_sets.force.outer.halfspaces, rtol=1e-10, atol=1e-9)
    export_sets(s2q_sets, tmp_path / "j", table_format="json")
    d = json.loads((tmp_path / "j" / "s2q-prototype-moment.json").read_text())
    assert d["dimension"] == 2 and d["measure"] == "area" and np.allclose(d["normal"], [1, 0, 0])
    assert np.allclose(d["inner"]["vertices"], s2q_sets.moment.inner.vertices)


def test_failure_midway_leaves_no_files(tmp_path, s2q_sets, monkeypatch):
    calls = {"n": 0}
    real = export_mod.trimesh.Trimesh.export

    def flaky(self, *a, **k):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(self, *a, **k)

    monkeypatch.setattr(export_mod.trimesh.Trimesh, "export", flaky)
    with pytest.raises(KeyboardInterrupt):
        export_sets(s2q_sets, tmp_path, mesh_format="ply")
    assert list(tmp_path.iterdir()) == []


def test_bad_formats_are_rejected(tmp_path, s2q_sets):
    with pytest.raises(ArgumentError, match="mesh_format"):
        export_sets(s2q_sets, tmp_path, mesh_format="fbx")
    with pytest.raises(ArgumentError, match="table_format"):
        export_sets(s2q_sets, tmp_path, table_format="xml")
