"""``smqtool allocate``: optimal thrust allocation (9)-(12) of one wrench, or of hover.

Calls :func:`smqtool.allocation.allocate`; the document is
:meth:`smqtool.allocation.result.AllocationResult.to_dict`, the table
:func:`smqtool.report.terminal.allocation_lines`.
"""

from __future__ import annotations

from functools import partial
from typing import Annotated

import numpy as np
import typer

from smqtool.cli._common import DesignArg, SmqCommand, SolverOpt, app, emit
from smqtool.errors import ArgumentError
from smqtool.io.loader import load_design


@app.command("allocate", cls=SmqCommand)
def allocate_cmd(
    design: DesignArg,
    wrench: Annotated[
        tuple[float, float, float, float, float, float] | None,
        typer.Option(
            "--wrench",
            metavar="FX FY FZ TX TY TZ",
            help="Wrench U = (u_f, u_tau) to produce, F_O at the system CoM, in N and N m (NED: +FZ is down).",
        ),
    ] = None,
    hover: Annotated[bool, typer.Option("--hover", help="Allocate the level-hover wrench U = G.")] = False,
    solver: SolverOpt = "auto",
    json_out: Annotated[bool, typer.Option("--json", help="Print the allocation as JSON (keys in README).")] = False,
) -> None:
    """Allocate a wrench (or hover) to thrust vectors.

    Minimum 1/2|Lambda|^2 inside the joint cones and thrust bounds, Eqs. (9)-(12). Exit 1 if infeasible.
    """
    if (wrench is None) == (not hover):
        raise ArgumentError("--wrench/--hover", "give exactly one of --wrench FX FY FZ TX TY TZ or --hover")
    if wrench is not None and not np.all(np.isfinite(wrench)):
        raise ArgumentError("--wrench", "components must be finite numbers")
    loaded = load_design(design)
    platform = loaded.platform
    from smqtool.allocation import allocate

    U = platform.G() if hover else np.asarray(wrench, dtype=float)
    res = allocate(platform, U, solver=solver)  # a solver that cannot handle the design: exit 2, naming it
    from smqtool.report.documents.allocation import allocation_document
    from smqtool.report.terminal import allocation_lines

    lines = partial(allocation_lines, platform.name, [q.name for q in platform.quadrotors], res, hover)
    why = "infeasible: no thrust vectors inside the joint cones and thrust bounds produce this wrench"
    doc = allocation_document(platform, solver, res)
    emit(doc, json_out, lines, inputs={"design": loaded.path}, ok=res.feasible, why=why)
