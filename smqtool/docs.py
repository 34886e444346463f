"""Build the documentation site: ``python -m smqtool.docs build [--out DIR] [--quick-gallery]``.

The site is MkDocs with the Material theme, and mkdocstrings (numpydoc style) for the API
reference; its configuration is ``mkdocs.yml`` at the repository root and its pages are ``docs/``.
The build needs a checkout (the pages are not installed with the package) and no network:
Material's Google fonts are off (``theme.font: false``), no plugin fetches anything.

Steps: copy ``docs/`` into a temporary folder; draw the gallery there (``scripts/gallery.py``:
the bundled designs' figures by smqtool's own plot functions, so they cannot drift); give a page
the navigation names but that is still missing a one-line placeholder; run MkDocs with
``--strict`` (any warning, such as a broken link or an unknown reference, fails the build) into
``--out`` (default ``smqtool-out/site``). Nothing is written into ``docs/``.
"""

from __future__ import annotations

import argparse
import importlib.util
import logging
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType

#: Units in square brackets after a bracketed list in a docstring (``[yaw, pitch, roll] [rad]``, the
#: project's unit convention) read as a Markdown reference link; such a "reference" is not a broken
#: cross-reference, so it alone is not a warning. Any other unresolved target still fails the build.
UNIT_TARGETS = frozenset({"-", "s", "rad", "deg", "m", "N", "N m", "kg", "Hz", "m/s", "m/s^2", "rad/s", "1/s"})
_AUTOREFS_LOGGER = "mkdocs.plugins.mkdocs_autorefs._internal.plugin"
_UNIT_REF = re.compile(r"Could not find cross-reference target '(?P<target>[^']*)'$")

#: Pages the navigation may name before their authors have written them.
PLACEHOLDERS = {"interactive.md": "# Interactive 3-D views\n\nThis page is being written.\n"}


def find_root(start: Path | None = None) -> Path:
    """The repository root: the first of ``start`` (default: the working folder) and its parents,
    then the package's parents, that holds ``mkdocs.yml`` and ``docs/``.

    Raises
    ------
    FileNotFoundError
        No such folder (an installed copy without the sources).
    """
    here = (start or Path.cwd()).resolve()
    pkg = Path(__file__).resolve().parent
    for p in [here, *here.parents, *pkg.parents]:
        if (p / "mkdocs.yml").is_file() and (p / "docs").is_dir():
            return p
    raise FileNotFoundError("no mkdocs.yml with a docs/ folder here or above: build the docs from a checkout")


def load_gallery(root: Path) -> ModuleType:
    """Import ``scripts/gallery.py`` of the checkout at ``root``."""
    path = root / "scripts" / "gallery.py"
    spec = importlib.util.spec_from_file_location("smqtool_docs_gallery", path)
    if spec is None or spec.loader is None:
        raise FileNotFoundError(f"{path}: cannot be imported")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def stage(root: Path, into: Path, quick_gallery: bool = False) -> Path:
    """Copy ``root/docs`` to ``into/docs``, draw the gallery there and add the placeholders; return it."""
    docs = into / "docs"
    shutil.copytree(root / "docs", docs)
    load_gallery(root).write_gallery(docs, quick=quick_gallery)
    for name, text in PLACEHOLDERS.items():
        if not (docs / name).exists():
            (docs / name).write_text(text, encoding="utf-8")
    return docs


def build(
    out: Path | None = None, *, root: Path | None = None, quick_gallery: bool = False, strict: bool = True
) -> Path:
    """Build the site into ``out`` (default ``<root>/smqtool-out/site``) and return it.

    Parameters
    ----------
    out : Path, optional
        Output folder (replaced).
    root : Path, optional
        The checkout (default :func:`find_root`).
    quick_gallery : bool
        Draw the gallery with less work (the test build); same kinds of figure.
    strict : bool
        Warnings are errors (the default, as in CI).

    Raises
    ------
    DocsBuildError
        A warning in strict mode (broken link, missing page, bad reference) or a build error;
        the message lists the warnings.
    """
    from mkdocs.commands.build import build as mk_build
    from mkdocs.config import load_config
    from mkdocs.exceptions import Abort

    root = root or find_root()
    site = (out or root / "smqtool-out" / "site").resolve()
    handler, units = _Collect(), _UnitRefs()
    log, refs = logging.getLogger("mkdocs"), logging.getLogger(_AUTOREFS_LOGGER)
    log.addHandler(handler)
    refs.addFilter(units)
    try:
        with tempfile.TemporaryDirectory(prefix="smqtool-docs-") as tmp:
            docs = stage(root, Path(tmp), quick_gallery)
            cfg = load_config(str(root / "mkdocs.yml"), docs_dir=str(docs), site_dir=str(site), strict=strict)
            mk_build(cfg)
    except Abort as e:
        raise DocsBuildError("; ".join([str(e), *handler.messages])) from None
    finally:
        log.removeHandler(handler)
        refs.removeFilter(units)
    return site


class DocsBuildError(Exception):
    """The site did not build: MkDocs' message followed by every warning (strict mode)."""


class _UnitRefs(logging.Filter):
    """Drops autorefs' warning about a unit in brackets (:data:`UNIT_TARGETS`), keeps every other record."""

    def filter(self, record: logging.LogRecord) -> bool:
        m = _UNIT_REF.search(record.getMessage())
        return not (m and m.group("target") in UNIT_TARGETS)


class _Collect(logging.Handler):
    """Keeps MkDocs' warnings (and prints them on stderr, as ``mkdocs build`` does)."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        msg = f"{record.levelname}: {record.getMessage()}"
        self.messages.append(msg)
        print(msg, file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m smqtool.docs", description="Build the smqtool documentation site.")
    sub = ap.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="build the site (offline, warnings as errors)")
    b.add_argument("--out", type=Path, default=None, help="output folder (default smqtool-out/site)")
    b.add_argument("--quick-gallery", action="store_true", help="draw the gallery with less work")
    b.add_argument("--no-strict", action="store_true", help="report warnings without failing")
    args = ap.parse_args(argv)
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        site = build(args.out, quick_gallery=args.quick_gallery, strict=not args.no_strict)
    except (DocsBuildError, FileNotFoundError) as e:
        print(f"error: docs build: {e}", file=sys.stderr)
        return 1
    print(f"site: {site / 'index.html'} ({time.perf_counter() - t0:.1f} s wall, {time.process_time() - c0:.1f} s CPU)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
