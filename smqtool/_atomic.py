"""Atomic file output: write to a temporary file (or folder) beside the target, then rename.

An interrupted or failed run never leaves a partial output file, nor a new
empty or half-filled output folder, behind.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "staged_folder", "write_text_atomic", "write_bytes_atomic", "write_folder_atomic"]


def _usual_mode(path: Path, base: int) -> None:
    """Give ``path`` the mode a plain ``open``/``mkdir`` would (mkstemp/mkdtemp create it private)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, base & ~umask)


def _make_parents(folder: Path) -> list[Path]:
    """Create the missing folders down to ``folder``; returns the ones created, deepest last."""
    missing: list[Path] = []
    p = folder
    while not p.exists():
        missing.append(p)
        p = p.parent
    done: list[Path] = []
    try:
        for m in reversed(missing):
            m.mkdir()
            done.append(m)
    except BaseException:
        _remove_empty(done)
        raise
    return done


def _remove_empty(created: list[Path]) -> None:
    for m in reversed(created):
        try:
            m.rmdir()
        except OSError:
            break


@contextmanager
def atomic_path(target: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to ``target``; rename it onto ``target`` on success.

    The temporary file keeps the target's suffix (so writers that look at the
    extension, like matplotlib or trimesh, still work). On any exception,
    including KeyboardInterrupt, the temporary file is removed.
    """
    target = Path(target)
    created = _make_parents(target.parent)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=f".part{target.suffix}", dir=target.parent)
    except BaseException:
        _remove_empty(created)
        raise
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        if tmp_path.exists():
            _usual_mode(tmp_path, 0o666)
        os.replace(tmp_path, target)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        _remove_empty(created)
        raise


def write_text_atomic(target: str | os.PathLike[str], text: str) -> Path:
    """Write text atomically; returns the target path."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(target)


def write_bytes_atomic(target: str | os.PathLike[str], writer: Callable[[Path], None]) -> Path:
    """Call ``writer(tmp_path)`` and move the result onto ``target`` atomically."""
    with atomic_path(target) as tmp:
        writer(tmp)
    return Path(target)


def write_folder_atomic(folder: str | os.PathLike[str], files: Mapping[str, str | bytes]) -> dict[str, Path]:
    """Write ``files`` (name -> text or bytes) into ``folder``: all of them or none.

    The files are written into a temporary folder beside ``folder``, which is then
    renamed onto ``folder`` (a missing ``folder``, and missing parents, appear only at
    that moment) or, when ``folder`` exists, whose files are renamed into it one by
    one. On any exception, including KeyboardInterrupt, the temporary folder and any
    parents created for it are removed.

    Parameters
    ----------
    folder : path
    files : mapping of str to str or bytes
        Plain file names (no separators); text is written as UTF-8.

    Returns
    -------
    dict of str to Path
        Where each file ended up.
    """
    folder = Path(folder)
    for name in files:
        if not name or Path(name).name != name or name in (".", ".."):
            raise ValueError(f"not a plain file name: {name!r}")
    created = _make_parents(folder.parent)
    tmp: Path | None = None
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".part", dir=folder.parent))
        for name, content in files.items():
            data = content.encode("utf-8") if isinstance(content, str) else content
            (tmp / name).write_bytes(data)
            _usual_mode(tmp / name, 0o666)
        if folder.exists():
            for name in files:
                os.replace(tmp / name, folder / name)
            tmp.rmdir()
        else:
            _usual_mode(tmp, 0o777)
            os.rename(tmp, folder)
    except BaseException:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        _remove_empty(created)
        raise
    return {name: folder / name for name in files}


@contextmanager
def staged_folder(folder: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary folder whose files move into ``folder`` on success: all of them or none.

    For outputs that several steps write and that must appear together. The
    temporary folder is hidden inside ``folder`` when it exists, else beside it
    (then ``folder`` and its missing parents appear only at the end). Files keep
    their names, so files that refer to each other by relative paths stay valid.
    On any exception, including KeyboardInterrupt, the temporary folder and any
    parents created for it are removed.
    """
    folder = Path(folder)
    exists = folder.is_dir()
    created = [] if exists else _make_parents(folder.parent)
    tmp: Path | None = None
    try:
        where = folder if exists else folder.parent
        tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name or 'out'}.", suffix=".part", dir=where))
        yield tmp
        if exists:
            for name in sorted(q.name for q in tmp.iterdir()):
                os.replace(tmp / name, folder / name)
            tmp.rmdir()
        else:
            _usual_mode(tmp, 0o777)
            os.rename(tmp, folder)
    except BaseException:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        _remove_empty(created)
        raise
