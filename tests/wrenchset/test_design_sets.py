"""``wrenchset/design_sets.py``: the sets of ``feasible-set compute`` (built, summarised, exported) and the
``--wrenches`` overlay of ``plot``."""

import numpy as np
import pytest

from smqtool.errors import ArgumentError
from smqtool.io.loader import load_design
from smqtool.wrenchset.design_sets import compute_sets, overlay, read_overlay
from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets
from smqtool.wrenchset.queries import summarise


@pytest.fixture(scope="module")
def platform():
    return load_design("s3q-prototype").platform


def test_compute_sets_is_the_library_s_sets_and_summary(platform, tmp_path):
    r = compute_sets(platform, 64, 0, out=tmp_path / "o", formats=("ply", "json"))
    ref = summarise(platform, feasible_sets(platform, directions=64, refine=0))
    assert r.summary.sets.force.inner.measure == pytest.approx(ref.sets.force.inner.measure, rel=1e-12)
    assert r.summary.hover_margin.value == pytest.approx(ref.hover_margin.value, rel=1e-9)
    assert r.files and sorted(str(p) for p in (tmp_path / "o").iterdir()) == sorted(r.files)
    assert {f.rsplit(".", 1)[-1] for f in r.files} == {"ply", "json"}
    assert compute_sets(platform, 64, 0).files is None


def test_read_overlay_refuses_a_folder_naming_the_option(tmp_path):
    assert read_overlay(None) is None
    with pytest.raises(ArgumentError) as exc:
        read_overlay(tmp_path)
    assert exc.value.name == "--wrenches" and str(exc.value).endswith("is a folder, not a CSV file")


def test_overlay_allocates_every_row(platform, tmp_path):
    f = tmp_path / "w.csv"
    G = platform.G()
    rows = "".join(f"{k},{','.join(map(str, G))}\n" for k in range(3))
    f.write_text("t,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3\n" + rows)
    batch = overlay(platform, read_overlay(f))
    assert batch is not None and np.all(batch.feasible) and batch.feasible.shape == (3,)
    assert overlay(platform, None) is None
