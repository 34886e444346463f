"""``smqtool plan``: a certified, time-optimised trajectory through a route's waypoints and corridor.

Calls :func:`smqtool.planning.plan.plan_route`; the document is
:meth:`smqtool.planning.result.PlanResult.to_dict`, the figure
:func:`smqtool.report.plan_plot.plot_plan`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from smqtool.cli._common import (
    EXIT_VERDICT,
    DpiOpt,
    SmqCommand,
    app,
    check_output_folder,
    console,
    print_inputs,
    print_json,
    stop,
)
from smqtool.errors import InfeasibleError


@app.command("plan", cls=SmqCommand)
def plan_cmd(
    design: Annotated[str, typer.Argument(help="Design YAML file, or the name of a bundled design.")],
    route: Annotated[str, typer.Argument(help="Route YAML file, or the name of a bundled route (designs/routes).")],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out", help="Folder for the task, its CSVs and the plot (default smqtool-out/plan_<design>_<route>)."
        ),
    ] = None,
    json_out: Annotated[
        bool, typer.Option("--json", help="Print the result as JSON (keys in docs/planning.md).")
    ] = False,
    uncertainty: Annotated[
        str | None,
        typer.Option("--uncertainty", help="Uncertainty file (or bundled name): plan against every vertex of the set."),
    ] = None,
    dpi: DpiOpt = None,
) -> None:
    """Plan a certified trajectory through a route (exit 1 if none).

    Passes the waypoints within their tolerances inside the corridor, time-optimised under the exact sets;
    writes <route>-planned.yaml (+ CSVs, certify-trajectory accepts it) and <route>-planned.png.
    """
    if out is not None:
        check_output_folder(out)
    from smqtool.io.loader import load_design
    from smqtool.planning.plan import check_supported, plan_route
    from smqtool.planning.route_file import load_route

    loaded = load_design(design)
    spec = load_route(route)
    if out is None:
        from smqtool.report.preflight import default_out_dir

        out = default_out_dir("plan", "rigid", loaded.platform.name, spec.name)
        check_output_folder(out)
    unc = None
    if uncertainty is not None:
        from smqtool.robust.uncertainty_file import load_uncertainty

        unc = load_uncertainty(uncertainty)
    check_supported(loaded.platform, spec, unc)  # exit 2 before any output
    if not json_out:
        print_inputs({"design": loaded.path, "route": spec.source} | ({"uncertainty": uncertainty} if unc else {}))
    try:
        res = plan_route(loaded.platform, spec, out, unc)
    except InfeasibleError as exc:
        if json_out:
            print_json({"route": spec.name, "design": loaded.platform.name, "status": "unflyable", "reason": str(exc)})
        stop(EXIT_VERDICT, f"cannot fly: {exc}")
    from smqtool.report.figure_io import save_figure
    from smqtool.report.plan_plot import plot_plan

    plot = save_figure(plot_plan(res, spec), out / f"{spec.name}-planned.png", dpi or 110)
    doc = res.to_dict()
    doc["outputs"]["plot"] = str(plot)
    if json_out:
        print_json(doc)
    else:
        for line in _lines(doc):
            console.print(line, highlight=False, soft_wrap=True)
    if not res.certified:
        stop(EXIT_VERDICT, None if json_out else f"not certified: {res.reason}")


def _lines(doc: dict[str, Any]) -> list[str]:
    """The terminal lines of a plan document."""
    verdict = "CERTIFIED" if doc["certified"] else "NOT CERTIFIED"
    base = doc["baseline_time_optimal_s"]
    vs = f"baseline {base:.3f} s (ratio {doc['ratio_to_baseline']:.3f})" if base is not None else "no baseline"
    lb = doc["lower_bound_s"]
    bound = f"; lower bound {lb:.3f} s" if lb is not None else ""
    c = doc["certification"]
    out = [
        f"{doc['route']} on {doc['design']}: {verdict}, {doc['duration_s']:.3f} s; {vs}{bound}",
        f"  solved in {doc['solve_time_s']:.2f} s ({doc['cpu_time_s']:.2f} s CPU), {doc['iterations']} candidate "
        f"paths, {doc['socp_solves']} SOCPs; path: {doc['path']}; repair: {doc['repair']['local_rounds']} local "
        f"rounds, alpha {doc['repair']['alpha']:.4g}",
        f"  certified at {c['samples']} samples and {c['dense_samples']} between them: "
        f"{c['infeasible_samples']} + {c['dense_infeasible']} infeasible, peak use {100 * c['worst_utilisation']:.1f}%",
    ]
    for k, w in enumerate(doc["waypoints"][1:-1], start=1):
        out.append(
            f"  points[{k}]: passed at {w['distance_m']:.3f} m, t = {w['time_s']:.3f} s, {w['speed_m_s']:.2f} m/s"
        )
    if doc["robust"] is not None:
        r = doc["robust"]
        out.append(f"  robust ({r['uncertainty']}, {r['vertices']} vertices): {r['verdict']}")
    for key, path in doc["outputs"].items():
        out.append(f"wrote {key}: {path}")
    return out
