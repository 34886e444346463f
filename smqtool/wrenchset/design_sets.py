"""The feasible sets of one design as ``feasible-set compute|plot`` ask for them: built, summarised, exported,
with the wrenches to overlay read and allocated.

:func:`compute_sets` composes :func:`smqtool.wrenchset.polytopes.force_moment_sets.feasible_sets`,
:func:`smqtool.wrenchset.queries.summarise` and :func:`smqtool.wrenchset.polytopes.export.export_sets`;
:func:`read_overlay` reads a ``--wrenches`` file and :func:`overlay` allocates its rows.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from smqtool.errors import ArgumentError

if TYPE_CHECKING:
    from smqtool.allocation.batch import BatchAllocation
    from smqtool.model.platform import Platform
    from smqtool.wrenchset.queries import FeasibleSetSummary
    from smqtool.wrenchset.wrench_file import WrenchSamples

__all__ = ["SetsComputation", "compute_sets", "overlay", "read_overlay"]


@dataclass(frozen=True)
class SetsComputation:
    """What :func:`compute_sets` computed and wrote.

    Attributes
    ----------
    summary : FeasibleSetSummary
        The sets (``summary.sets``), G's feasibility and the margins.
    files : tuple of str, or None
        The meshes and tables written (None when no folder was given).
    """

    summary: FeasibleSetSummary
    files: tuple[str, ...] | None


def compute_sets(
    platform: Platform,
    directions: int,
    refine: int,
    slice: str = "none",
    method: str = "closed-form",
    progress: Callable[[str, int], None] | None = None,
    out: Path | None = None,
    formats: tuple[str, str] = ("stl", "csv"),
) -> SetsComputation:
    """Build the feasible force and moment sets, summarise them and, with ``out``, export them.

    Parameters
    ----------
    platform : Platform
    directions, refine, slice, method, progress :
        As :func:`smqtool.wrenchset.polytopes.force_moment_sets.feasible_sets`.
    out : Path, optional
        Folder for the meshes and the vertex/half-space tables (created).
    formats : (str, str)
        Mesh format (stl, ply, obj, glb) and table format (csv, json).
    """
    from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets
    from smqtool.wrenchset.queries import summarise

    sets = feasible_sets(platform, directions=directions, refine=refine, slice=slice, method=method, progress=progress)
    files = None
    if out is not None:
        from smqtool.wrenchset.polytopes.export import export_sets

        files = tuple(str(p) for p in export_sets(sets, out, *formats))
    return SetsComputation(summarise(platform, sets), files)


def read_overlay(path: Path | None) -> WrenchSamples | None:
    """The ``--wrenches`` file to overlay (None without one).

    Raises
    ------
    ArgumentError
        ``path`` is a folder (named ``--wrenches``).
    DesignError
        A malformed CSV (:func:`smqtool.wrenchset.wrench_file.load_wrench_csv`).
    """
    if path is None:
        return None
    if path.is_dir():
        raise ArgumentError("--wrenches", f"{str(path) or repr(str(path))} is a folder, not a CSV file")
    from smqtool.wrenchset.wrench_file import load_wrench_csv

    return load_wrench_csv(path)


def overlay(platform: Platform, samples: WrenchSamples | None) -> BatchAllocation | None:
    """Every row of ``samples`` allocated (the fastest valid solver); None without samples."""
    if samples is None:
        return None
    from smqtool.allocation import allocate_batch

    return allocate_batch(platform, samples.U)
