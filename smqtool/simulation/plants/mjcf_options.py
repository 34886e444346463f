"""The options of ``smqtool export mjcf``, checked as options: every error names its command-line option.

:func:`check_mjcf_options` refuses a NaN, infinite or non-positive value before any work;
:func:`export_design_mjcf` is :func:`smqtool.simulation.plants.mjcf.export_mjcf` with the library's argument
errors renamed to the options (``joint_offset`` -> ``--joint-offset``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from smqtool.errors import ArgumentError

if TYPE_CHECKING:
    from smqtool.model.platform import Platform

__all__ = ["OPTION_NAMES", "check_mjcf_options", "export_design_mjcf"]

#: The arguments of :func:`~smqtool.simulation.plants.mjcf.platform_to_mjcf` that are command-line options.
OPTION_NAMES = ("joint_offset", "joint_friction", "thrust_lag", "solref_stop", "cone_sides", "cone_fit", "timestep")


def _option(name: str) -> str:
    return "--" + name.replace("_", "-")


def check_mjcf_options(out: Path | None = None, **values: float | None) -> None:
    """Refuse a NaN or infinite value (typer's float parser takes them), and ``solref_stop`` or ``timestep``
    <= 0, naming the option (:class:`ArgumentError`); None is the default, accepted. ``out``, the file to write,
    must not be a folder, and its folder must be writable (``--out``)."""
    from smqtool.io.out_paths import check_output_file

    for name, v in values.items():
        if v is not None and not math.isfinite(v):
            raise ArgumentError(_option(name), f"must be a finite number (got {v})")
    for name in ("solref_stop", "timestep"):
        v = values.get(name)
        if v is not None and v <= 0:
            raise ArgumentError(_option(name), f"must be a finite number > 0 (got {v:g})")
    if out is not None and out.is_dir():
        raise ArgumentError("--out", f"{out} is a directory; give a file name")
    if out is not None:
        check_output_file(out)  # a parent that is a file, or a read-only folder


def export_design_mjcf(platform: Platform, path: Path, **options: Any) -> Path:
    """Write the MJCF model of ``platform`` to ``path`` (:func:`~smqtool.simulation.plants.mjcf.export_mjcf`).

    Raises
    ------
    ArgumentError
        An option value the model refuses, named by its command-line option (:data:`OPTION_NAMES`).
    """
    from smqtool.simulation.plants.mjcf import export_mjcf

    try:
        return export_mjcf(platform, path, **options)
    except ArgumentError as exc:
        if exc.name not in OPTION_NAMES:
            raise
        raise ArgumentError(_option(exc.name), exc.problem) from None
