"""Load platform design files (YAML) into :class:`~smqtool.model.Platform`.

This module (with :mod:`smqtool.io.schema`) is the only place that knows
YAML. The schema is documented in the README ("Design files"). Loading is
strict: unknown keys, wrong shapes, non-finite numbers and physically
impossible values are rejected with one ``FILE: field.path: problem`` line.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from smqtool.errors import DesignError
from smqtool.io.locate import bundled_names, designs_dir, resolve_named_file
from smqtool.io.schema import Reader, join, printable
from smqtool.model.platform import Frame, Platform, Quadrotor
from smqtool.registry import FIGURES

__all__ = [
    "REFERENCE_FIGURES",
    "Design",
    "ReferenceFigure",
    "bundled_designs",
    "designs_dir",
    "load_design",
    "load_yaml",
    "resolve_design_path",
]

#: Figures a ``reference`` entry may be compared against: the registry's capability figures.
REFERENCE_FIGURES = tuple(
    f.key for f in FIGURES if f.key not in ("hover_margin_lower_bound", "rank", "condition_number")
)

_QUAD_KEYS = ("mass", "inertia", "joint_axis", "joint_range_deg", "max_thrust", "joint_offset", "joint_friction")
#: Optional quadrotor keys (used by the MuJoCo model only) and their defaults.
_QUAD_DEFAULTS = {"joint_offset": 0.0, "joint_friction": 0.0}
#: Smallest joint range phi_i accepted [deg] (below it the joint is a rigid mount in all but name).
MIN_JOINT_RANGE_DEG = 1.0


@dataclass(frozen=True)
class ReferenceFigure:
    """A literature figure to show beside the computed one.

    Attributes
    ----------
    figure : str
        One of :data:`REFERENCE_FIGURES`.
    value : float
        The printed value, in the figure's unit.
    label : str
        Where it comes from, e.g. "Table I, payload".
    note : str
        Caveats (e.g. "the paper does not define how it was measured").
    """

    figure: str
    value: float
    label: str
    note: str = ""


@dataclass(frozen=True)
class Design:
    """A loaded design file: the platform plus the literature figures it cites.

    Attributes
    ----------
    platform : Platform
    reference : tuple of ReferenceFigure
    path : Path
        The file it was read from.
    """

    platform: Platform
    reference: tuple[ReferenceFigure, ...]
    path: Path


def bundled_designs() -> list[str]:
    """Names of the bundled platform designs (file stems in ``designs/``)."""
    return bundled_names(designs_dir())


def resolve_design_path(spec: str | Path) -> Path:
    """A design given by path, or by name (``./designs/<name>.yaml`` first, then bundled).

    Raises
    ------
    DesignError
        When neither a file nor a design of that name exists, or the file cannot be accessed.
    """
    return resolve_named_file(spec, designs_dir(), "design", DesignError)


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that reads YAML 1.2 floats (``1e-3``, ``1e9``) and rejects duplicate keys."""


_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _mapping_no_duplicates(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "mapping keys must be strings (got a list or mapping as a key)", key_node.start_mark
            ) from None
        if key in seen:
            shown = printable(repr(key))[:80]
            raise yaml.constructor.ConstructorError(None, None, f"duplicate key {shown}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_no_duplicates)

#: Largest YAML input file [bytes] (design, task, scenario and gains files are a few kB).
MAX_YAML_BYTES = 1_000_000
#: Deepest nesting of lists and mappings in a YAML file, and most values in one (aliases counted each time).
MAX_YAML_DEPTH = 32
MAX_YAML_NODES = 200_000


#: Path components shown when naming a too-deeply nested field (the rest is elided).
_SHOWN_DEPTH = 6


def _size_problem(doc: Any) -> tuple[str, str]:
    """``(field, why)`` when ``doc`` is too deep or too big (``("", "")`` when it is not).

    Iterative, stops at the first excess; ``field`` is the dotted path of the
    too-deeply nested value (its first ``_SHOWN_DEPTH`` components), "" for the size.
    """
    stack: list[tuple[Any, tuple[str | int, ...]]] = [(doc, ())]
    count = 0
    while stack:
        node, keys = stack.pop()
        count += 1
        if count > MAX_YAML_NODES:
            return "", f"holds more than {MAX_YAML_NODES:,} values (counting each use of an alias)"
        if isinstance(node, dict | list):
            if len(keys) + 1 > MAX_YAML_DEPTH:
                return _shown_path(keys), f"nested more than {MAX_YAML_DEPTH} levels deep"
            items = node.items() if isinstance(node, dict) else enumerate(node)
            stack.extend((v, (*keys, k)) for k, v in items)
    return "", ""


def _shown_path(keys: tuple[Any, ...]) -> str:
    """Dotted path of ``keys`` (non-string keys shown by ``repr``), elided after ``_SHOWN_DEPTH`` components."""
    path = ""
    for k in keys[:_SHOWN_DEPTH]:
        path = join(path, k if isinstance(k, str | int) and not isinstance(k, bool) else repr(k)[:40])
    return path + ("..." if len(keys) > _SHOWN_DEPTH else "")


_OPENS = (
    yaml.BlockMappingStartToken,
    yaml.BlockSequenceStartToken,
    yaml.FlowMappingStartToken,
    yaml.FlowSequenceStartToken,
)
_CLOSES = (yaml.BlockEndToken, yaml.FlowMappingEndToken, yaml.FlowSequenceEndToken)


def _too_deep_at(text: str) -> str:
    """`` at line L, column C`` where ``text`` first opens more than MAX_YAML_DEPTH collections ("" if unknown).

    Uses the (iterative) token scanner, for files too deep for the recursive composer.
    """
    depth = 0
    try:
        for tok in yaml.scan(text, Loader=_StrictLoader):
            if isinstance(tok, _OPENS):
                depth += 1
                if depth > MAX_YAML_DEPTH:
                    return f" at line {tok.start_mark.line + 1}, column {tok.start_mark.column + 1}"
            elif isinstance(tok, _CLOSES):
                depth -= 1
    except (yaml.YAMLError, RecursionError):
        pass
    return ""


def load_yaml(path: Path, error: type[DesignError] = DesignError) -> Any:
    """Parse a YAML file strictly (duplicate keys are errors; ``1e-3`` is a number).

    At most MAX_YAML_BYTES bytes and MAX_YAML_DEPTH levels of nesting. I/O and
    syntax problems become ``error`` with the line and column.
    """
    try:
        size = path.stat().st_size
        if size > MAX_YAML_BYTES:
            raise error(str(path), "", f"file is {size:,} bytes, at most {MAX_YAML_BYTES:,} allowed")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(str(path), "", f"cannot read file ({exc.__class__.__name__}: {exc})") from None
    try:
        doc = yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise error(str(path), "", f"malformed YAML{where}: {printable(problem)}") from None
    except RecursionError:
        raise error(str(path), "", f"nested more than {MAX_YAML_DEPTH} levels deep{_too_deep_at(text)}") from None
    field, problem = _size_problem(doc)
    if problem:
        raise error(str(path), field, problem)
    return doc


def load_design(spec: str | Path) -> Design:
    """Load and validate a design file.

    Parameters
    ----------
    spec : str or Path
        A path to a YAML design file or the name of a bundled design.

    Returns
    -------
    Design

    Raises
    ------
    DesignError
        With ``FILE: field.path: problem`` for any malformed or impossible input.
    """
    path = resolve_design_path(spec)
    doc = load_yaml(path)
    return parse_design(doc, str(path), path)


def _quad_fields(r: Reader, node: Any, path: str, base: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key in _QUAD_KEYS:
        if key not in node:
            continue
        sub = join(path, key)
        v = node[key]
        if key == "mass":
            out[key] = r.number(v, sub, gt=0.0)
        elif key == "inertia":
            out[key] = r.inertia(v, sub)
        elif key == "joint_axis":
            out[key] = r.unit_vector(v, sub)
        elif key == "joint_range_deg":
            out[key] = math.radians(r.number(v, sub, ge=MIN_JOINT_RANGE_DEG, lt=90.0))
        elif key == "max_thrust":
            out[key] = r.number(v, sub, gt=0.0)
        elif key == "joint_offset":
            out[key] = r.number(v, sub, ge=-1.0, le=1.0)
        elif key == "joint_friction":
            out[key] = r.number(v, sub, ge=0.0)
    return out


def parse_design(doc: Any, source: str, path: Path | None = None) -> Design:
    """Validate a parsed YAML document (see :func:`load_design`)."""
    r = Reader(source)
    top = r.mapping(
        doc,
        "",
        required=("name", "frame", "quadrotors"),
        optional=("description", "gravity", "defaults", "tool_tip", "reference"),
    )
    name = r.name(top["name"], "name")
    description = r.string(top.get("description", ""), "description")
    gravity = r.number(top.get("gravity", 9.81), "gravity", gt=0.0)

    fr = r.mapping(top["frame"], "frame", required=("mass", "inertia"), optional=("com",))
    frame_mass = r.number(fr["mass"], "frame.mass", gt=0.0)
    frame_J = r.inertia(fr["inertia"], "frame.inertia")
    com = r.vector(fr["com"], "frame.com") if "com" in fr else np.zeros(3)

    defaults: dict[str, Any] = {}
    if "defaults" in top:
        dn = r.mapping(top["defaults"], "defaults", required=(), optional=_QUAD_KEYS)
        defaults = _quad_fields(r, dn, "defaults", {})

    quads_node = r.sequence(top["quadrotors"], "quadrotors", min_len=1)
    quads: list[Quadrotor] = []
    for k, qn in enumerate(quads_node):
        qp = join("quadrotors", k)
        q = r.mapping(qn, qp, required=("position",), optional=("name",) + _QUAD_KEYS)
        fields = _quad_fields(r, q, qp, defaults)
        for key in _QUAD_KEYS:
            if key not in fields and key not in _QUAD_DEFAULTS:
                raise r.fail(join(qp, key), "required (not given here nor in defaults)")
        qname = r.name(q.get("name", f"q{k + 1}"), join(qp, "name"))
        pos = r.vector(q["position"], join(qp, "position")) - com
        quads.append(
            Quadrotor(
                name=qname,
                position=pos,
                mass=fields["mass"],
                inertia=fields["inertia"],
                joint_axis=fields["joint_axis"],
                joint_range=fields["joint_range_deg"],  # stored in rad
                max_thrust=fields["max_thrust"],
                joint_offset=fields.get("joint_offset", 0.0),
                joint_friction=fields.get("joint_friction", 0.0),
            )
        )
    _check_distinct(r, quads)
    tool_tip = r.vector(top["tool_tip"], "tool_tip") - com if "tool_tip" in top else None

    reference: list[ReferenceFigure] = []
    if "reference" in top:
        for k, en in enumerate(r.sequence(top["reference"], "reference")):
            ep = join("reference", k)
            e = r.mapping(en, ep, required=("figure", "value", "label"), optional=("note",))
            fig = r.string(e["figure"], join(ep, "figure"))
            if fig not in REFERENCE_FIGURES:
                raise r.fail(join(ep, "figure"), f"unknown figure {fig!r} (one of: {', '.join(REFERENCE_FIGURES)})")
            reference.append(
                ReferenceFigure(
                    figure=fig,
                    value=r.number(e["value"], join(ep, "value")),
                    label=r.string(e["label"], join(ep, "label")),
                    note=r.string(e.get("note", ""), join(ep, "note")),
                )
            )

    platform = Platform(
        name=name,
        frame=Frame(mass=frame_mass, inertia=frame_J),
        quadrotors=tuple(quads),
        gravity=gravity,
        tool_tip=tool_tip,
        description=description,
        source=source,
    )
    return Design(platform=platform, reference=tuple(reference), path=path or Path(source))


def _check_distinct(r: Reader, quads: list[Quadrotor]) -> None:
    for j in range(len(quads)):
        for i in range(j):
            if quads[i].name == quads[j].name:
                raise r.fail(
                    join(join("quadrotors", j), "name"), f"duplicates the name of quadrotors[{i}] ({quads[i].name!r})"
                )
            if np.linalg.norm(quads[i].position - quads[j].position) < 1e-6:
                raise r.fail(
                    join(join("quadrotors", j), "position"),
                    f"duplicates the attachment point of quadrotors[{i}]",
                )
