"""Design loading: bundled designs, defaults, CoM offsets, strict rejection of bad files."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smqtool.errors import DesignError
from smqtool.io import bundled_designs, load_design

BAD = Path(__file__).parent / "bad"

# file stem -> the field path (and problem words) the one-line message must name
BAD_CASES = {
    "unknown-key": ("quadrotors[1].masss", "unknown key"),
    "wrong-shape": ("quadrotors[1].position", "list of 3 numbers"),
    "non-finite": ("frame.mass", "finite"),
    "negative-mass": ("quadrotors[2].mass", "> 0"),
    "inertia-not-pd": ("frame.inertia", "positive definite"),
    "joint-range": ("defaults.joint_range_deg", "< 90"),
    "zero-axis": ("quadrotors[0].joint_axis", "zero length"),
    "duplicate-point": ("quadrotors[2].position", "duplicates"),
    "no-quadrotors": ("quadrotors", "at least 1"),
    "malformed": ("line 13", "malformed YAML"),
    "not-a-number": ("defaults.max_thrust", "must be a number"),
    "missing-key": ("frame.mass", "missing"),
    "not-mapping": ("(top level)", "mapping"),
    "duplicate-key": ("line 16", "duplicate key 'gravity'"),
    "duplicate-name": ("quadrotors[2].name", "duplicates the name"),
}


def test_every_bad_case_has_a_file():
    assert {p.stem for p in BAD.glob("*.yaml")} == set(BAD_CASES)


def test_bundled_designs_load_and_include_required_ones():
    names = bundled_designs()
    for req in ("s3q-prototype", "s2q-prototype", "collinear-3q", "s4q-square", "s6q-hexagon", "s3q-tilted"):
        assert req in names
    for n in names:
        d = load_design(n)
        assert d.platform.n >= 1 and d.platform.mbar > 0


def test_prototype_values_match_section_vi():
    for name, mass, n in (("s3q-prototype", 2.31, 3), ("s2q-prototype", 1.54, 2)):
        p = load_design(name).platform
        assert p.mbar == pytest.approx(mass, abs=1e-9)
        assert p.n == n
        np.testing.assert_allclose(np.degrees(p.joint_range), 32.0)
        np.testing.assert_allclose(p.max_thrust, 11.8)
        np.testing.assert_allclose(p.p, np.tile([0, 0, 1.0], (n, 1)))
        for i in range(n):
            for j in range(i):
                assert np.linalg.norm(p.d[i] - p.d[j]) == pytest.approx(1.0, abs=1e-8)  # |d_i - d_j| = 1 m
                assert (p.d[i] - p.d[j])[2] == pytest.approx(0.0)


def test_com_offset_shifts_positions_and_tool_tip(tmp_path):
    text = """
name: shifted
frame: {mass: 1.0, inertia: [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.2]], com: [0.1, 0.2, 0.0]}
defaults: {mass: 0.5, inertia: [0.01, 0.01, 0.02], joint_axis: [0, 0, 2], joint_range_deg: 30, max_thrust: 10}
quadrotors:
  - {position: [1.1, 0.2, 0]}
  - {position: [0.1, 1.2, 0], joint_range_deg: 20}
tool_tip: [0.6, 0.7, 0.3]
"""
    f = tmp_path / "d.yaml"
    f.write_text(text)
    p = load_design(f).platform
    np.testing.assert_allclose(p.x, [[1, 0, 0], [0, 1, 0]])
    np.testing.assert_allclose(p.tool_tip, [0.5, 0.5, 0.3])
    np.testing.assert_allclose(p.p[0], [0, 0, 1])  # normalised
    np.testing.assert_allclose(np.degrees(p.joint_range), [30, 20])
    assert [q.name for q in p.quadrotors] == ["q1", "q2"]


@pytest.mark.parametrize("stem", sorted(BAD_CASES))
def test_bad_file_raises_design_error_naming_field(stem):
    with pytest.raises(DesignError) as ei:
        load_design(BAD / f"{stem}.yaml")
    field, words = BAD_CASES[stem]
    msg = str(ei.value)
    assert msg.startswith(str(BAD / f"{stem}.yaml") + ": ")
    assert field in msg and words in msg


@pytest.mark.parametrize("stem", sorted(BAD_CASES))
def test_bad_file_through_real_subprocess_exits_2_with_one_line(stem):
    path = BAD / f"{stem}.yaml"
    r = subprocess.run(
        [sys.executable, "-m", "smqtool", "check-design", str(path)], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 2
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    field, words = BAD_CASES[stem]
    assert str(path) in lines[0] and field in lines[0] and words in lines[0]
    assert "Traceback" not in r.stderr


def test_unknown_design_name():
    with pytest.raises(DesignError, match="no such design file or bundled design"):
        load_design("no-such-design")


def test_yaml_1_2_floats_are_numbers(tmp_path):
    f = tmp_path / "e.yaml"
    f.write_text(
        "name: e\nframe: {mass: 5e-1, inertia: [5e-2, 5e-2, 9e-2]}\n"
        "defaults: {mass: 6e-1, inertia: [3.4e-3, 3.4e-3, 6e-3], joint_axis: [0, 0, 1], joint_range_deg: 3.2e1,"
        " max_thrust: 1.18e1}\n"
        "quadrotors:\n  - {position: [0.5, 0, 0]}\n  - {position: [-0.25, 0.43, 0]}\n"
        "  - {position: [-0.25, -0.43, 0]}\n"
    )
    p = load_design(f).platform
    assert p.frame.mass == pytest.approx(0.5) and p.max_thrust[0] == pytest.approx(11.8)
