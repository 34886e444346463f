"""The package's shape: layers import only downward, no import loops, small modules and functions.

These checks read the source with :mod:`ast` (nothing is imported), so they hold for
every module, including ones no other test imports. The layer order is the one drawn in
``docs/architecture.md``.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "smqtool"

#: Subpackages from the bottom layer to the top one; a module may import only from its own layer or below.
LAYERS = [
    "geometry",
    "model",
    "io",
    "allocation",
    "wrenchset",
    "trajectory",
    "robust",
    "planning",
    "control",
    "simulation",
    "campaign",
    "studio",
    "report",
    "cli",
]
#: Top-level modules below every layer (imported from anywhere).
BASE = {"errors", "_atomic", "_version", "_jit", "registry", "parallel", "limits"}
MAX_MODULE_LINES = 450
MAX_FUNCTION_LINES = 80


def _modules() -> list[Path]:
    return sorted(p for p in PKG.rglob("*.py") if "_designs" not in p.parts)


def _dotted(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"
    )


def _imports(path: Path) -> list[tuple[str, int]]:
    """(imported smqtool module, line) for every runtime import in ``path`` (TYPE_CHECKING blocks excluded)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_type_checking(node):
            for sub in node.body:
                skip.update(id(n) for n in ast.walk(sub))
    here = _dotted(path)
    package = here if path.name == "__init__.py" else here.rsplit(".", 1)[0]
    found: list[tuple[str, int]] = []
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            found += [(a.name, node.lineno) for a in node.names if a.name.startswith("smqtool")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.startswith("smqtool"):
                found.append((mod, node.lineno))
                found += [(f"{mod}.{a.name}", node.lineno) for a in node.names if _exists(f"{mod}.{a.name}")]
    return found


def _exists(dotted: str) -> bool:
    p = ROOT / Path(*dotted.split("."))
    return p.with_suffix(".py").exists() or (p / "__init__.py").exists()


def _layer(dotted: str) -> int | None:
    parts = dotted.split(".")
    if len(parts) < 2:
        return None
    if parts[1] in LAYERS:
        return LAYERS.index(parts[1])
    if parts[1] in BASE:
        return -1
    return None


def test_every_subpackage_has_a_layer() -> None:
    subs = {p.name for p in PKG.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert subs <= set(LAYERS), f"subpackages without a layer: {sorted(subs - set(LAYERS))}"


def test_imports_only_go_downward() -> None:
    bad = []
    for path in _modules():
        me = _layer(_dotted(path))
        if me is None:
            continue
        for mod, line in _imports(path):
            other = _layer(mod)
            if other is not None and other > me:
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {mod}")
    assert not bad, "upward imports:\n" + "\n".join(bad)


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(u: str) -> list[str] | None:
        state[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            if state.get(v) == 1:
                return stack[stack.index(v) :] + [v]
            if v not in state and (c := visit(v)):
                return c
        stack.pop()
        state[u] = 2
        return None

    for node in sorted(graph):
        if node not in state and (c := visit(node)):
            return c
    return None


def test_no_import_loops_between_modules() -> None:
    graph: dict[str, set[str]] = {}
    for path in _modules():
        me = _dotted(path)
        deps = {m for m, _ in _imports(path) if _exists(m) and m != me}
        # A package's __init__ re-exporting its children is not a loop through the children.
        graph[me] = {d for d in deps if not (path.name == "__init__.py" and d.startswith(me + "."))}
        graph[me] = {d for d in graph[me] if not me.startswith(d + ".") or d.count(".") == 0}
    cycle = _cycle(graph)
    assert cycle is None, "import loop: " + " -> ".join(cycle or [])


_CSV = re.compile(r"\b(loadtxt|savetxt|genfromtxt|read_csv|to_csv)\b|^\s*import csv\b|^\s*from csv\b", re.M)


def test_only_io_touches_yaml_and_csv() -> None:
    bad = []
    for path in _modules():
        if path.relative_to(PKG).parts[0] == "io":
            continue
        text = path.read_text(encoding="utf-8")
        if re.search(r"^\s*(import yaml|from yaml)\b", text, re.M) or _CSV.search(text):
            bad.append(str(path.relative_to(ROOT)))
    assert not bad, "YAML/CSV outside io/: " + ", ".join(bad)


MAX_MODULES_PER_PACKAGE = 16


def test_no_package_is_a_flat_warehouse() -> None:
    """A package holds at most about 15 modules at one level; a bigger wing gets subpackages."""
    big = []
    for pkg in [PKG, *(p for p in PKG.rglob("*") if p.is_dir() and (p / "__init__.py").exists())]:
        n = sum(1 for m in pkg.glob("*.py") if m.name != "__init__.py")
        if pkg != PKG and n > MAX_MODULES_PER_PACKAGE:
            big.append(f"{pkg.relative_to(ROOT)} ({n})")
    assert not big, "packages with too many modules at one level: " + ", ".join(big)


def test_module_sizes() -> None:
    big = [
        f"{p.relative_to(ROOT)} ({n})"
        for p in _modules()
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES
    ]
    assert not big, "modules over 450 lines: " + ", ".join(big)


def _compiled(fn: ast.FunctionDef) -> bool:
    names = []
    for d in fn.decorator_list:
        target = d.func if isinstance(d, ast.Call) else d
        names.append(ast.unparse(target))
    return any("jit" in n or "vectorize" in n for n in names)


def test_function_sizes() -> None:
    """Functions stay under 80 lines; a longer compiled kernel must say why in its docstring."""
    bad = []
    for path in _modules():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            n = (node.end_lineno or node.lineno) - node.lineno + 1
            if n <= MAX_FUNCTION_LINES:
                continue
            doc = ast.get_docstring(node) or ""
            if _compiled(node) and "long" in doc.lower():
                continue
            bad.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({n} lines)")
    assert not bad, "functions over 80 lines:\n" + "\n".join(bad)


#: Underscored names that are public API (namedtuple's methods, ``os._exit``): not another module's privates.
PUBLIC_UNDERSCORED = {"_replace", "_asdict", "_fields", "_make", "_field_defaults"}
#: Accesses allowed where they are (module: attribute expressions), each with its reason or its owner to fix.
PRIVATE_READ_ALLOWED = {
    # os._exit is the standard library's documented immediate exit (no clean-up), not a private attribute.
    "smqtool/__main__.py": {"os._exit"},
    "smqtool/cli/_interrupt.py": {"os._exit"},
}


def _defined_names(tree: ast.AST) -> set[str]:
    """Names a module defines: functions, classes, assigned names, imports, and ``self.`` / ``cls.`` attributes."""
    names: set[str] = set()
    for n in ast.walk(tree):
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(n.name)
        elif isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store):
            names.add(n.id)
        elif isinstance(n, ast.alias):
            names.add((n.asname or n.name).split(".")[-1])
        elif (
            isinstance(n, ast.Attribute)
            and isinstance(n.ctx, ast.Store)
            and isinstance(n.value, ast.Name)
            and n.value.id in ("self", "cls")
        ):
            names.add(n.attr)
    return names


def _foreign_private_accesses(path: Path) -> list[str]:
    """``X._name`` reads and writes in ``path`` where X is not self/cls and the module does not define ``_name``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    own = _defined_names(tree)
    allowed = PRIVATE_READ_ALLOWED.get(path.relative_to(ROOT).as_posix(), set())
    out = []
    for n in ast.walk(tree):
        if not isinstance(n, ast.Attribute) or not n.attr.startswith("_"):
            continue
        if (n.attr.startswith("__") and n.attr.endswith("__")) or n.attr in PUBLIC_UNDERSCORED or n.attr in own:
            continue
        if isinstance(n.value, ast.Name) and n.value.id in ("self", "cls"):
            continue
        if ast.unparse(n) not in allowed:
            out.append(f"{path.relative_to(ROOT)}:{n.lineno} {ast.unparse(n)}")
    return out


def test_no_module_reads_another_modules_private_attributes() -> None:
    """A module uses another module's objects through their public names (records, methods), not ``obj._name``."""
    bad = [hit for path in _modules() for hit in _foreign_private_accesses(path)]
    assert not bad, "private attributes of another module:\n" + "\n".join(bad)


def test_the_private_attribute_check_can_fail(tmp_path: Path) -> None:
    """The rule flags a foreign private read and write, and passes self/cls, its own names, dunders."""
    mod = tmp_path / "m.py"
    mod.write_text(
        "class A:\n    def __init__(self):\n        self._mine = 1\n    def f(self, o):\n"
        "        o._theirs = self._mine + o._mine + o.__dict__.__len__()\n        return o._other\n"
    )
    global ROOT
    old, ROOT = ROOT, tmp_path
    try:
        hits = _foreign_private_accesses(mod)
    finally:
        ROOT = old
    assert hits == ["m.py:5 o._theirs", "m.py:6 o._other"]


@pytest.mark.parametrize("where", ["smqtool", "tests", "README.md", "docs"])
def test_no_reference_outside_the_repository(where: str) -> None:
    """The product carries its own documentation: nothing cites files a clone does not have."""
    pattern = re.compile(r"\.\./shared|NOTES\.md")
    root = ROOT / where
    files = [root] if root.is_file() else [p for p in root.rglob("*") if p.suffix in {".py", ".md", ".yaml"}]
    hits = [
        f"{p.relative_to(ROOT)}:{i}"
        for p in files
        if p != Path(__file__).resolve()
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
        if pattern.search(line)
    ]
    assert not hits, "references outside the repository: " + ", ".join(hits[:20])
