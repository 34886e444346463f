"""``smqtool export mjcf``: write a design's MuJoCo multibody model (MJCF XML, ``docs/mujoco.md``).

Calls :func:`smqtool.simulation.plants.mjcf_options.export_design_mjcf` (its options checked by
:func:`~smqtool.simulation.plants.mjcf_options.check_mjcf_options`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import typer

from smqtool.cli._common import DesignArg, SmqCommand, app, console, print_inputs
from smqtool.io.loader import load_design

__all__ = ["export_app"]

export_app = typer.Typer(
    help="Export a design to other tools' formats (MuJoCo MJCF).", no_args_is_help=True, rich_markup_mode=None
)
app.add_typer(export_app, name="export")


@export_app.command("mjcf", cls=SmqCommand)
def mjcf(
    design: DesignArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output MJCF file (.xml), written atomically.")],
    joint_offset: Annotated[
        float | None,
        typer.Option(
            "--joint-offset",
            metavar="M",
            help="Joint centre to quadrotor CoM along the thrust axis "
            "[m]; + = joint above the CoM; 0 = ideal joint at the CoM. Default: the design file's (else 0).",
        ),
    ] = None,
    joint_friction: Annotated[
        float | None,
        typer.Option(
            "--joint-friction",
            metavar="NM",
            min=0.0,
            help="Dry friction of each joint hinge [N m]. Default: the design file's.",
        ),
    ] = None,
    thrust_lag: Annotated[
        float,
        typer.Option("--thrust-lag", metavar="S", min=0.0, help="First-order thrust lag time constant [s]; 0 = none."),
    ] = 0.0,
    solref_stop: Annotated[
        float, typer.Option("--solref-stop", metavar="S", help="Joint-stop time constant [s] (>= 2 timesteps).")
    ] = 0.005,
    cone_sides: Annotated[
        int, typer.Option("--cone-sides", metavar="K", help="Sides of the joint-cone polygon (even, >= 8).")
    ] = 16,
    cone_fit: Annotated[
        Literal["inscribed", "circumscribed"],
        typer.Option("--cone-fit", help="Polygon inscribed in the cone (never exceeds phi) or circumscribed."),
    ] = "inscribed",
    timestep: Annotated[float, typer.Option("--timestep", metavar="S", help="MuJoCo timestep [s].")] = 0.001,
    fixed_frame: Annotated[
        bool, typer.Option("--fixed-frame", help="Weld the frame to the world (study the joints alone).")
    ] = False,
) -> None:
    """Write a design's MuJoCo model (MJCF XML).

    Free frame, quadrotors on cone-limited spherical joints, rotor actuators.
    """
    from smqtool.simulation.plants.mjcf_options import check_mjcf_options, export_design_mjcf  # not for --help

    opts = dict(joint_offset=joint_offset, joint_friction=joint_friction, thrust_lag=thrust_lag,
                solref_stop=solref_stop, timestep=timestep)  # fmt: skip
    check_mjcf_options(out, **opts)  # and --out: a folder, or a read-only one, refused before any work
    loaded = load_design(design)
    platform = loaded.platform
    path = export_design_mjcf(platform, out, cone_sides=cone_sides, cone_fit=cone_fit, fixed_frame=fixed_frame, **opts)
    print_inputs({"design": loaded.path})
    console.print(f"wrote {path} ({platform.n} quadrotors, {cone_sides}-sided {cone_fit} joint cones)", highlight=False)
