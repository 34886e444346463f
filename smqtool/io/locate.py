"""Where input files are: a path, or a name looked up in the working directory's ``designs/`` and then bundled.

Bundled designs live in ``designs/`` (source checkout) or ``smqtool/_designs``
(installed wheel), tasks in its ``tasks/``, routes in its ``routes/``, scenarios in its ``scenarios/`` and
sweep files in its ``sweeps/`` folder. A name (not an existing path) is looked
up first in ``./designs/`` (``./designs/tasks/``, ``./designs/scenarios/``,
``./designs/sweeps/``) of the working directory,
then in the bundled copy; the functions return the file used.
"""

from __future__ import annotations

from pathlib import Path

from smqtool.errors import DesignError, TaskError

__all__ = [
    "bundled_names",
    "designs_dir",
    "is_file",
    "local_folder",
    "resolve_named_file",
    "routes_dir",
    "scenarios_dir",
    "sweeps_dir",
    "tasks_dir",
]


def designs_dir() -> Path:
    """Folder holding the bundled designs (source checkout or installed wheel)."""
    here = Path(__file__).resolve().parent.parent
    for cand in (here / "_designs", here.parent / "designs"):
        if cand.is_dir():
            return cand
    return here.parent / "designs"


def tasks_dir() -> Path:
    """Folder of the bundled tasks (``designs/tasks``)."""
    return designs_dir() / "tasks"


def scenarios_dir() -> Path:
    """Folder of the bundled scenarios (``designs/scenarios``)."""
    return designs_dir() / "scenarios"


def routes_dir() -> Path:
    """Folder of the bundled route files of ``smqtool plan`` (``designs/routes``)."""
    return designs_dir() / "routes"


def sweeps_dir() -> Path:
    """Folder of the bundled sweep files (``designs/sweeps``)."""
    return designs_dir() / "sweeps"


def bundled_names(folder: Path) -> list[str]:
    """Names (file stems) of the YAML files in ``folder``, sorted."""
    return sorted(p.stem for p in folder.glob("*.yaml"))


def local_folder(folder: Path) -> Path | None:
    """The working directory's counterpart of a bundled folder: ``./designs`` for ``designs/``,
    ``./designs/tasks`` for ``designs/tasks`` (absolute); None for other folders."""
    bundled = designs_dir().resolve()
    f = folder.resolve()
    if f == bundled:
        return Path.cwd() / "designs"
    if f.parent == bundled:
        return Path.cwd() / "designs" / f.name
    return None


def is_file(path: Path, error: type[DesignError] = DesignError) -> bool:
    """``path.is_file()``, with a file that cannot be looked at (permissions, ...) as one ``error`` line."""
    try:
        return path.is_file()
    except (OSError, ValueError) as exc:
        raise error(str(path), "", f"cannot access the file ({exc.__class__.__name__})") from None


def resolve_named_file(spec: str | Path, folder: Path, kind: str, error: type[DesignError] = TaskError) -> Path:
    """A file given by path, or by name: ``<name>.yaml`` in the working directory's ``designs/`` first, then bundled.

    Parameters
    ----------
    spec : str or Path
        A path, or a name (``<name>.yaml``, looked up in :func:`local_folder` of ``folder``, then in ``folder``).
    folder : Path
        Where bundled files live (``designs/``, ``designs/tasks``, ``designs/scenarios``).
    kind : str
        What is looked for, for the message (``design``, ``task``, ``scenario``).
    error : type of DesignError

    Returns
    -------
    Path
        The file used (the resolved path, absolute when found by name).

    Raises
    ------
    DesignError
        (``error``) neither a file nor a known name (the message lists the bundled names), or
        a file that cannot be accessed.
    """
    p = Path(spec)
    if is_file(p, error):
        return p
    local = local_folder(folder)
    for where in ([local] if local is not None else []) + [folder]:
        cand = where / f"{spec}.yaml"
        if is_file(cand, error):
            return cand
    names = ", ".join(bundled_names(folder))
    raise error(str(spec), "", f"no such {kind} file or bundled {kind} (bundled: {names})")
