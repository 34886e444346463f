"""Write the force/moment polytopes to disk: meshes (trimesh) and vertex / half-space tables.

Every file is first written to a temporary file beside its target (see
:mod:`smqtool._atomic`) and all of them are renamed onto their targets only
after the last one was written, so an error or an interrupt leaves no partial
file behind.

Files, for ``PREFIX = <design>[-hover]-<force|moment>-<inner|outer>``:

* ``PREFIX.<stl|ply|obj|glb>``: the boundary triangles (a flat polygon is a
  fan of triangles; segments and points have no mesh);
* ``PREFIX-vertices.csv`` (columns ``x1,x2,x3``, F_O, N or N m) and
  ``PREFIX-halfspaces.csv`` (columns ``a1,a2,a3,b`` meaning ``a.x <= b``), or
  with ``table_format="json"`` one ``<design>[-hover]-<force|moment>.json``
  holding both polytopes, the Hausdorff bound and the set's dimension.
"""

from __future__ import annotations

from contextlib import ExitStack
from pathlib import Path
from typing import Any

import trimesh

from smqtool._atomic import atomic_path
from smqtool.errors import ArgumentError, SmqError
from smqtool.io.tables import json_table_text, matrix_csv_text
from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets
from smqtool.wrenchset.polytopes.polytope import Polytope, SetApproximation

__all__ = ["MESH_FORMATS", "TABLE_FORMATS", "export_sets", "set_to_dict"]

MESH_FORMATS = ("stl", "ply", "obj", "glb")
TABLE_FORMATS = ("csv", "json")


def _poly_dict(p: Polytope) -> dict[str, Any]:
    return {
        "measure": p.measure,
        "vertices": p.vertices.tolist(),
        "faces": p.faces.tolist(),
        "halfspaces": p.halfspaces.tolist(),
    }


def set_to_dict(s: SetApproximation, with_polytopes: bool = True) -> dict[str, Any]:
    """A JSON-ready description of one set (keys listed in the README, "feasible-set")."""
    d: dict[str, Any] = {
        "set": s.name,
        "unit": s.unit,
        "dimension": s.dimension,
        "measure": s.measure_name,
        "normal": None if s.normal is None else s.normal.tolist(),
        "directions": s.directions,
        "method": s.method,
        "hausdorff_bound": s.hausdorff_bound,
        "diameter": s.diameter,
        "relative_bound": s.relative_bound,
        "measure_inner": s.inner.measure,
        "measure_outer": s.outer.measure,
    }
    if with_polytopes:
        d["inner"] = _poly_dict(s.inner)
        d["outer"] = _poly_dict(s.outer)
    return d


def export_sets(
    sets: FeasibleSets, out_dir: str | Path, mesh_format: str = "stl", table_format: str = "csv"
) -> list[Path]:
    """Write meshes and tables of both sets into ``out_dir`` (created if needed).

    Parameters
    ----------
    sets : FeasibleSets
    out_dir : path
    mesh_format : {"stl", "ply", "obj", "glb"}
    table_format : {"csv", "json"}

    Returns
    -------
    list of Path
        The files written, in order.

    Raises
    ------
    ArgumentError
        Unknown format, or ``out_dir`` exists and is not a directory.
    SmqError
        The directory cannot be written.
    """
    if mesh_format not in MESH_FORMATS:
        raise ArgumentError("mesh_format", f"must be one of {', '.join(MESH_FORMATS)}, not {mesh_format!r}")
    if table_format not in TABLE_FORMATS:
        raise ArgumentError("table_format", f"must be one of {', '.join(TABLE_FORMATS)}, not {table_format!r}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ArgumentError("out_dir", f"{out} is not a directory")
    stem = sets.design + ("-hover" if sets.slice == "hover" else "")
    written: list[Path] = []
    try:
        with ExitStack() as stack:
            for block in ("force", "moment"):
                s = sets.set(block)
                for kind, poly in (("inner", s.inner), ("outer", s.outer)):
                    prefix = f"{stem}-{block}-{kind}"
                    if len(poly.faces):
                        target = out / f"{prefix}.{mesh_format}"
                        tmp = stack.enter_context(atomic_path(target))
                        mesh = trimesh.Trimesh(poly.vertices, poly.faces, process=False)
                        mesh.export(file_obj=str(tmp), file_type=mesh_format)
                        written.append(target)
                    if table_format == "csv":
                        unit = s.unit.replace(" ", "")
                        for suffix, header, rows in (
                            ("vertices", f"x1_{unit},x2_{unit},x3_{unit}", poly.vertices),
                            ("halfspaces", f"a1,a2,a3,b_{unit}", poly.halfspaces),
                        ):
                            target = out / f"{prefix}-{suffix}.csv"
                            tmp = stack.enter_context(atomic_path(target))
                            tmp.write_text(matrix_csv_text(header, rows), encoding="utf-8")
                            written.append(target)
                if table_format == "json":
                    target = out / f"{stem}-{block}.json"
                    tmp = stack.enter_context(atomic_path(target))
                    tmp.write_text(json_table_text(set_to_dict(s)), encoding="utf-8")
                    written.append(target)
    except OSError as exc:
        raise SmqError(f"{out}: cannot write ({exc.strerror or exc})") from None
    return written
