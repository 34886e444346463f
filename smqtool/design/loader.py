"""Load platform design files (YAML) into :class:`~smqtool.model.Platform`.

This module (with :mod:`smqtool.design.schema`) is the only place that knows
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

from smqtool.design.schema import Reader, join
from smqtool.errors import DesignError
from smqtool.model.platform import Frame, Platform, Quadrotor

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

#: Figures a ``reference`` entry may be compared against (keys of ``check-design --json``).
REFERENCE_FIGURES = (
    "mass_kg",
    "max_payload_kg",
    "max_lateral_force_N.north",
    "max_lateral_force_N.east",
    "max_lateral_force_N.min_over_directions",
    "max_horizontal_force_N",
    "max_torque_Nm.roll",
    "max_torque_Nm.pitch",
    "max_torque_Nm.yaw",
    "hover_margin",
)

_QUAD_KEYS = ("mass", "inertia", "joint_axis", "joint_range_deg", "max_thrust")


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


def designs_dir() -> Path:
    """Folder holding the bundled designs (source checkout or installed wheel)."""
    here = Path(__file__).resolve().parent.parent
    for cand in (here / "_designs", here.parent / "designs"):
        if cand.is_dir():
            return cand
    return here.parent / "designs"


def bundled_designs() -> list[str]:
    """Names of the bundled platform designs (file stems in ``designs/``)."""
    return sorted(p.stem for p in designs_dir().glob("*.yaml"))


def resolve_design_path(spec: str | Path) -> Path:
    """A design given by path, or by the name of a bundled design.

    Raises
    ------
    DesignError
        When neither a file nor a bundled design of that name exists.
    """
    p = Path(spec)
    if p.is_file():
        return p
    cand = designs_dir() / f"{spec}.yaml"
    if cand.is_file():
        return cand
    names = ", ".join(bundled_designs())
    raise DesignError(str(spec), "", f"no such design file or bundled design (bundled: {names})")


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
        if key in seen:
            raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_no_duplicates)


def load_yaml(path: Path, error: type[DesignError] = DesignError) -> Any:
    """Parse a YAML file strictly (duplicate keys are errors; ``1e-3`` is a number).

    I/O and syntax problems become ``error`` with the line and column.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(str(path), "", f"cannot read file ({exc.__class__.__name__}: {exc})") from None
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise error(str(path), "", f"malformed YAML{where}: {problem}") from None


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
            out[key] = math.radians(r.number(v, sub, gt=0.0, lt=90.0))
        elif key == "max_thrust":
            out[key] = r.number(v, sub, gt=0.0)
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
    name = r.string(top["name"], "name")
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
            if key not in fields:
                raise r.fail(join(qp, key), "required (not given here nor in defaults)")
        qname = r.string(q.get("name", f"q{k + 1}"), join(qp, "name"))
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
