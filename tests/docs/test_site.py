"""The documentation site builds offline with warnings as errors, and its gallery is drawn by the code."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
import yaml

from smqtool import docs

ROOT = Path(__file__).resolve().parents[2]


def test_site_builds_strict(tmp_path: Path) -> None:
    t0 = time.process_time()
    site = docs.build(tmp_path / "site", root=ROOT, quick_gallery=True)
    cpu = time.process_time() - t0
    assert (site / "index.html").is_file()
    api = (site / "api" / "trajectory.html").read_text(encoding="utf-8")
    for obj in ("smqtool.trajectory.certify.certify", "smqtool.trajectory.time_scaling.time_scale"):
        assert f'id="{obj}"' in api, f"{obj} not rendered by mkdocstrings"
    for page in ("io", "allocation", "wrenchset", "simulation", "studio", "robust"):
        assert f'id="smqtool.{page}"' in (site / "api" / f"{page}.html").read_text(encoding="utf-8")
    assert 'id="smqtool.assess"' in (site / "api" / "index.html").read_text(encoding="utf-8")
    gallery = (site / "gallery.html").read_text(encoding="utf-8")
    shown = re.findall(r'src="(gallery/[^"]+\.png)"', gallery)
    assert len(shown) >= 7 and all((site / s).stat().st_size > 5000 for s in shown)
    index = (site / "index.html").read_text(encoding="utf-8")
    assert "fonts.googleapis" not in index and "fonts.gstatic" not in index
    assert not re.search(r'<script[^>]+src="https?://', index), "a script from the network"
    assert cpu < 60, f"the site build took {cpu:.1f} s CPU"


def test_a_broken_link_fails_the_build(tmp_path: Path) -> None:
    """--strict really is on: a page with a link to a missing page does not build."""
    root = tmp_path / "repo"
    (root / "docs").mkdir(parents=True)
    (root / "scripts").mkdir()
    (root / "scripts" / "gallery.py").write_text(
        "from pathlib import Path\n"
        "def write_gallery(root: Path, quick: bool = False) -> list[Path]:\n"
        "    (root / 'gallery.md').write_text('# Gallery\\n')\n"
        "    return [root / 'gallery.md']\n"
    )
    (root / "docs" / "index.md").write_text("# Home\n\nSee [the missing page](missing.md).\n")
    (root / "mkdocs.yml").write_text("site_name: t\nnav:\n  - index.md\n  - gallery.md\n  - interactive.md\n")
    with pytest.raises(docs.DocsBuildError, match="missing.md"):
        docs.build(tmp_path / "site", root=root)


def test_config_is_offline_and_numpydoc() -> None:
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    cfg = yaml.load(text, Loader=yaml.BaseLoader)  # BaseLoader: the python/object tag is kept as text
    assert cfg["theme"]["font"] == "false"
    assert cfg["strict"] == "true"
    plugins = [next(iter(p)) if isinstance(p, dict) else p for p in cfg["plugins"]]
    assert "social" not in plugins and "privacy" not in plugins
    opts = cfg["plugins"][1]["mkdocstrings"]["handlers"]["python"]["options"]
    assert opts["docstring_style"] == "numpy"


def test_every_nav_page_exists() -> None:
    """Every page the navigation names is in docs/, or generated (gallery) or a known placeholder."""
    names = re.findall(r":\s+(\S+\.md)\s*$", (ROOT / "mkdocs.yml").read_text(encoding="utf-8"), re.M)
    missing = [
        n for n in names if not (ROOT / "docs" / n).exists() and n != "gallery.md" and n not in docs.PLACEHOLDERS
    ]
    assert not missing


def test_full_gallery_kinds(tmp_path: Path) -> None:
    """The gallery script draws each kind of figure (quick settings) and every figure it lists exists."""
    gallery = docs.load_gallery(ROOT)
    files = gallery.write_gallery(tmp_path, quick=True)
    md = files[0].read_text(encoding="utf-8")
    for title, _ in gallery.SECTIONS:
        assert f"## {title}" in md
    for f in files[1:]:
        assert f.stat().st_size > 5000 and f"gallery/{f.name}" in md
    assert set(gallery.README_FIGURES.values()) <= {p.name for p in (ROOT / "docs" / "img").iterdir()}


def test_unit_filter_keeps_real_broken_references() -> None:
    import logging

    f = docs._UnitRefs()
    rec = logging.LogRecord(
        "x", logging.WARNING, "", 0, "a.md: Could not find cross-reference target '%s'", ("rad",), None
    )
    assert not f.filter(rec)
    rec.args = ("smqtool.nothing.Here",)
    assert f.filter(rec)


def test_build_outside_a_checkout_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(docs, "__file__", str(tmp_path / "site-packages" / "smqtool" / "docs.py"))
    assert docs.main(["build", "--out", str(tmp_path / "site")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: docs build: no mkdocs.yml")
    assert not (tmp_path / "site").exists()
