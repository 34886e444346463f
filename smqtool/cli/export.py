"""``smqtool export mjcf``: write a design's MuJoCo multibody model (MJCF XML, ``docs/mujoco.md``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from smqtool.cli._common import SmqCommand, app, bad_option, check_output_file, console, print_inputs
from smqtool.errors import ArgumentError
from smqtool.io.loader import load_design

__all__ = ["export_app"]

export_app = typer.Typer(
    help="Export a design to other tools' formats (MuJoCo MJCF).", no_args_is_help=True, rich_markup_mode=None
)
app.add_typer(export_app, name="export")

#: Kept here (not imported from the library) so that --help imports no solver.
CONE_FITS = ("inscribed", "circumscribed")
_OPTION_NAMES = ("joint_offset", "joint_friction", "thrust_lag", "solref_stop", "cone_sides", "cone_fit", "timestep")


def _number(name: str, text: str, *, lo: float | None = None, lo_open: bool = False) -> float:
    """Parse a float option (one 'error:' line and exit 2 when it is not a number or below its bound)."""
    try:
        v = float(text)
    except ValueError:
        raise bad_option(name, f"must be a number (got {text!r})") from None
    if not math.isfinite(v) or (lo is not None and (v < lo or (lo_open and v == lo))):
        bound = "" if lo is None else f" {'>' if lo_open else '>='} {lo:g}"
        raise bad_option(name, f"must be a finite number{bound} (got {text!r})")
    return v


@export_app.command("mjcf", cls=SmqCommand)
def mjcf(
    design: Annotated[str, typer.Argument(help="Design YAML file, or the name of a bundled design.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output MJCF file (.xml), written atomically.")],
    joint_offset: Annotated[
        str,
        typer.Option(
            "--joint-offset",
            metavar="M",
            help="Joint centre to quadrotor CoM along the thrust axis "
            "[m]; + = joint above the CoM; 0 = ideal joint at the CoM. Default: the design file's (else 0).",
        ),
    ] = "",
    joint_friction: Annotated[
        str,
        typer.Option(
            "--joint-friction", metavar="NM", help="Dry friction of each joint hinge [N m]. Default: the design file's."
        ),
    ] = "",
    thrust_lag: Annotated[
        str, typer.Option("--thrust-lag", metavar="S", help="First-order thrust lag time constant [s]; 0 = none.")
    ] = "0",
    solref_stop: Annotated[
        str, typer.Option("--solref-stop", metavar="S", help="Joint-stop time constant [s] (>= 2 timesteps).")
    ] = "0.005",
    cone_sides: Annotated[
        str, typer.Option("--cone-sides", metavar="K", help="Sides of the joint-cone polygon (even, >= 8).")
    ] = "16",
    cone_fit: Annotated[
        str, typer.Option("--cone-fit", help="Polygon inscribed in the cone (never exceeds phi) or circumscribed.")
    ] = "inscribed",
    timestep: Annotated[str, typer.Option("--timestep", metavar="S", help="MuJoCo timestep [s].")] = "0.001",
    fixed_frame: Annotated[
        bool, typer.Option("--fixed-frame", help="Weld the frame to the world (study the joints alone).")
    ] = False,
) -> None:
    """Write a design's MuJoCo model (MJCF XML).

    Free frame, quadrotors on cone-limited spherical joints, rotor actuators.
    """
    if cone_fit not in CONE_FITS:
        raise bad_option("--cone-fit", f"must be one of {', '.join(CONE_FITS)} (got {cone_fit!r})")
    try:
        sides = int(cone_sides)
    except ValueError:
        raise bad_option("--cone-sides", f"must be an integer (got {cone_sides!r})") from None
    if out.is_dir():
        raise bad_option("--out", f"{out} is a directory; give a file name")
    check_output_file(out)  # a parent that is a file, or a read-only folder: refused before any work
    opts = dict(
        joint_offset=_number("--joint-offset", joint_offset) if joint_offset else None,  # None: the design's
        joint_friction=_number("--joint-friction", joint_friction, lo=0.0) if joint_friction else None,
        thrust_lag=_number("--thrust-lag", thrust_lag, lo=0.0),
        solref_stop=_number("--solref-stop", solref_stop, lo=0.0, lo_open=True),
        timestep=_number("--timestep", timestep, lo=0.0, lo_open=True),
    )
    from smqtool.simulation.plants.mjcf import export_mjcf  # here: keeps --help free of the solver imports

    loaded = load_design(design)
    platform = loaded.platform
    try:
        path = export_mjcf(platform, out, cone_sides=sides, cone_fit=cone_fit, fixed_frame=fixed_frame, **opts)
    except ArgumentError as exc:  # library argument names -> the CLI's option names
        if exc.name not in _OPTION_NAMES:
            raise
        raise bad_option("--" + exc.name.replace("_", "-"), exc.problem) from None
    print_inputs({"design": loaded.path})
    console.print(f"wrote {path} ({platform.n} quadrotors, {sides}-sided {cone_fit} joint cones)", highlight=False)
