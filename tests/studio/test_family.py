"""Design families: layouts, tilt, frame model (against independent computations), YAML round trip."""

import math

import numpy as np
import pytest

from smqtool.io.design_writer import dump_design, write_design
from smqtool.io.loader import load_design, load_yaml, parse_design, resolve_design_path
from smqtool.studio.family import bar_positions, candidate_doc, frame_from_model, polygon_positions
from smqtool.studio.spec import FrameModel


@pytest.fixture(scope="module")
def base():
    return load_yaml(resolve_design_path("s3q-prototype"))


def test_polygon_side_and_circumradius_agree(base):
    a = candidate_doc(base, {"polygon.n": 5, "polygon.side_m": 0.8}, None, "a")
    pos = np.array([q["position"] for q in a["quadrotors"]])
    sides = np.linalg.norm(pos - np.roll(pos, -1, axis=0), axis=1)
    np.testing.assert_allclose(sides, 0.8, rtol=1e-12)
    b = candidate_doc(base, {"polygon.n": 5, "polygon.circumradius_m": 0.8 / (2 * math.sin(math.pi / 5))}, None, "b")
    np.testing.assert_allclose(np.array([q["position"] for q in b["quadrotors"]]), pos, atol=1e-12)


def test_s3q_prototype_geometry_is_reproduced(base):
    doc = candidate_doc(base, {"polygon.n": 3, "polygon.side_m": 1.0}, None, "s3q")
    got = parse_design(doc, "x").platform
    ref = load_design("s3q-prototype").platform
    np.testing.assert_allclose([q.position for q in got.quadrotors], [q.position for q in ref.quadrotors], atol=1e-8)
    assert got.mbar == pytest.approx(ref.mbar)


def test_outward_tilt_matches_the_bundled_tilted_design(base):
    doc = candidate_doc(base, {"polygon.n": 3, "polygon.side_m": 1.0, "tilt.outward_deg": 15.0}, None, "t")
    got = parse_design(doc, "x").platform
    ref = load_design("s3q-tilted").platform
    np.testing.assert_allclose(
        [q.joint_axis for q in got.quadrotors], [q.joint_axis for q in ref.quadrotors], atol=2e-6
    )
    inward = parse_design(candidate_doc(base, {"tilt.inward_deg": 15.0}, None, "i"), "x").platform
    for q, r in zip(inward.quadrotors, ref.quadrotors, strict=True):
        assert q.joint_axis[2] == pytest.approx(r.joint_axis[2], abs=1e-6)
        np.testing.assert_allclose(q.joint_axis[:2], -r.joint_axis[:2], atol=2e-6)


def _point_mass_frame(model, segments, hub_at, k=4000):
    """Independent: each rod as k point masses, hub as a point plus its own inertia."""
    pts, ms = [hub_at], [model.hub_mass]
    for a, b in segments:
        s = (np.arange(k) + 0.5) / k
        pts += list(a + np.outer(s, b - a))
        ms += [model.arm_mass_per_m * np.linalg.norm(b - a) / k] * k
    P, M = np.array(pts), np.array(ms)
    com = (M[:, None] * P).sum(0) / M.sum()
    R = P - com
    J = np.diag(model.hub_inertia) + sum(m * (r @ r * np.eye(3) - np.outer(r, r)) for m, r in zip(M, R, strict=True))
    return M.sum(), com, J


def test_frame_model_star_and_bar_against_point_masses():
    model = FrameModel(0.2, 0.35, (1e-4, 1e-4, 2e-4))
    pos = polygon_positions(4, 0.6) + np.array([0.1, -0.2, 0.0])
    M, com, J = frame_from_model(model, pos, bar=False)
    c = pos.mean(0)
    M2, com2, J2 = _point_mass_frame(model, [(c, p) for p in pos], c)
    assert M == pytest.approx(0.2 + 0.35 * 4 * 0.6, rel=1e-12)
    assert M == pytest.approx(M2, rel=1e-12)
    np.testing.assert_allclose(com, com2, atol=1e-12)
    np.testing.assert_allclose(J, J2, rtol=1e-6, atol=1e-9)
    bar = bar_positions(4, 0.5)
    M, com, J = frame_from_model(model, bar, bar=True)
    M2, com2, J2 = _point_mass_frame(model, [(bar[0], bar[-1])], bar.mean(0))
    assert M == pytest.approx(0.2 + 0.35 * 1.5, rel=1e-12)
    np.testing.assert_allclose(J, J2, rtol=1e-6, atol=1e-9)


def test_written_candidate_loads_as_the_analysed_design(base, tmp_path):
    model = FrameModel(0.15, 0.35, (1e-4, 1e-4, 2e-4))
    doc = candidate_doc(
        base,
        {
            "polygon.n": 4,
            "polygon.circumradius_m": 0.55,
            "tilt.inward_deg": 7.5,
            "joint_range_deg": 28.0,
            "max_thrust_N": 13.0,
            "quad_mass_kg": 0.65,
        },
        model,
        "c7",
    )
    p = write_design(tmp_path / "c7.yaml", doc, header="a header\nline two")
    loaded = load_design(p).platform
    direct = parse_design(doc, "x").platform
    assert loaded.name == "c7" and loaded.n == 4
    assert loaded.mbar == direct.mbar
    np.testing.assert_array_equal(loaded.Jbar, direct.Jbar)
    np.testing.assert_array_equal([q.joint_axis for q in loaded.quadrotors], [q.joint_axis for q in direct.quadrotors])
    assert all(q.max_thrust == 13.0 and q.mass == 0.65 for q in loaded.quadrotors)
    assert p.read_text().startswith("# a header\n# line two\n")


def test_dump_design_refuses_an_invalid_document(base):
    from smqtool.errors import DesignError

    doc = candidate_doc(base, {"design.frame.mass": -1.0}, None, "bad")
    with pytest.raises(DesignError, match="frame.mass"):
        dump_design(doc)
