"""``smqtool allocate``: optimal thrust allocation (9)-(12) of one wrench, or of hover."""

from __future__ import annotations

from typing import Annotated

import numpy as np
import typer
from rich.table import Table

from smqtool.cli._common import (
    EXIT_VERDICT,
    SmqCommand,
    app,
    bad_option,
    check_solver,
    console,
    err_console,
    print_inputs,
    print_json,
    safe,
)
from smqtool.io.loader import load_design

#: Accepted --solver values (kept here so that --help needs no solver import; checked against the library).


@app.command("allocate", cls=SmqCommand)
def allocate_cmd(
    design: Annotated[str, typer.Argument(help="Design YAML file, or the name of a bundled design.")],
    wrench: Annotated[
        tuple[float, float, float, float, float, float] | None,
        typer.Option(
            "--wrench",
            metavar="FX FY FZ TX TY TZ",
            help="Wrench U = (u_f, u_tau) to produce, F_O at the system CoM, in N and N m (NED: +FZ is down).",
        ),
    ] = None,
    hover: Annotated[bool, typer.Option("--hover", help="Allocate the level-hover wrench U = G.")] = False,
    solver: Annotated[
        str, typer.Option("--solver", help="auto | socp | barrier | dual | closed-form (auto = fastest valid one).")
    ] = "auto",
    json_out: Annotated[bool, typer.Option("--json", help="Print the allocation as JSON (keys in README).")] = False,
) -> None:
    """Allocate a wrench (or hover) to thrust vectors.

    Minimum 1/2|Lambda|^2 inside the joint cones and thrust bounds, Eqs. (9)-(12). Exit 1 if infeasible.
    """
    if (wrench is None) == (not hover):
        raise bad_option("--wrench/--hover", "give exactly one of --wrench FX FY FZ TX TY TZ or --hover")
    check_solver(solver)
    if wrench is not None and not np.all(np.isfinite(wrench)):
        raise bad_option("--wrench", "components must be finite numbers")
    loaded = load_design(design)
    platform = loaded.platform
    from smqtool.allocation import allocate, choose_solver

    name = choose_solver(platform, solver)
    U = platform.G() if hover else np.asarray(wrench, dtype=float)
    res = allocate(platform, U, solver=name)
    names = [q.name for q in platform.quadrotors]
    if json_out:
        doc = {"design": platform.name, "requested_solver": solver, **res.to_dict(names)}
        print_json(doc)
    else:
        print_inputs({"design": loaded.path})
        _render(platform.name, names, res, hover)
    if not res.feasible:
        if not json_out:
            err_console.print(
                "infeasible: no thrust vectors inside the joint cones and thrust bounds produce this wrench"
            )
        raise typer.Exit(EXIT_VERDICT)


def _vec(v: np.ndarray) -> str:
    """A wrench part (3,) as ``[a, b, c]`` with 4 decimals, or 4 significant digits when large (no overflow)."""
    return "[" + ", ".join(f"{x:.4f}" if abs(x) < 1e6 else f"{x:.4g}" for x in v.tolist()) + "]"


def _render(design: str, names: list[str], res: object, hover: bool) -> None:
    from smqtool.allocation import AllocationResult

    assert isinstance(res, AllocationResult)
    U = res.U
    what = "hover wrench G" if hover else "wrench"
    console.print(
        f"[bold]{safe(design)}[/bold]: {what} u_f = {safe(_vec(U[:3]))} N, u_tau = {safe(_vec(U[3:]))} N m (F_O at x_c)"
    )
    verdict = "FEASIBLE" if res.feasible else "INFEASIBLE"
    console.print(f"{verdict} — solver {safe(res.solver)}: {safe(res.status_text)}, {res.iterations} iterations")
    if not res.feasible:
        return
    t = Table(title_justify="left")
    for col in ("quadrotor", "Lambda_i, F_O [N]", "thrust [N]", "% max", "tilt [deg]", "% range"):
        t.add_column(safe(col), justify="right")
    L = res.Lambda
    for i, q in enumerate(names):
        t.add_row(
            safe(q),
            " ".join(f"{v:+.3f}" for v in L[i]),
            f"{res.thrust[i]:.4f}",
            f"{100 * res.thrust_use[i]:.1f}",
            f"{np.degrees(res.tilt[i]):.3f}",
            f"{100 * res.tilt_use[i]:.1f}",
        )
    console.print(t)
    console.print(f"cost 1/2|Lambda|^2 = {res.cost:.6g} N^2; active limits: {', '.join(res.active) or 'none'}")
    console.print(f"constraint violations [N]: {safe(str([float(f'{v:.2e}') for v in res.violation]))}")
