"""smqtool._atomic: all-or-nothing files and folders, nothing left behind on failure or interrupt."""

from __future__ import annotations

import os

import pytest

from smqtool._atomic import atomic_path, write_folder_atomic, write_text_atomic


def test_write_folder_creates_the_folder_and_its_parents_only_at_the_end(tmp_path):
    target = tmp_path / "a" / "b" / "run"
    paths = write_folder_atomic(target, {"x.txt": "hello", "y.bin": b"\x00\x01"})
    assert paths == {"x.txt": target / "x.txt", "y.bin": target / "y.bin"}
    assert (target / "x.txt").read_text() == "hello" and (target / "y.bin").read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in target.parent.iterdir()) == ["run"]  # no temporary folder left
    umask = os.umask(0)
    os.umask(umask)
    assert (target / "x.txt").stat().st_mode & 0o777 == 0o666 & ~umask


def test_write_folder_into_an_existing_folder_replaces_only_its_files(tmp_path):
    (tmp_path / "keep.txt").write_text("mine")
    (tmp_path / "x.txt").write_text("old")
    write_folder_atomic(tmp_path, {"x.txt": "new"})
    assert (tmp_path / "keep.txt").read_text() == "mine" and (tmp_path / "x.txt").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt", "x.txt"]


class _Boom(dict):
    """A mapping whose second value interrupts the writer (as Ctrl-C would)."""

    def items(self):
        yield "a.txt", "first"
        raise KeyboardInterrupt


def test_an_interrupted_folder_write_leaves_nothing_not_even_parents(tmp_path):
    files = _Boom({"a.txt": "", "b.txt": ""})
    with pytest.raises(KeyboardInterrupt):
        write_folder_atomic(tmp_path / "new" / "run", files)
    assert list(tmp_path.iterdir()) == []


def test_an_interrupted_file_write_leaves_no_file_and_no_new_parent(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with atomic_path(tmp_path / "p" / "q" / "f.txt") as tmp:
            tmp.write_text("partial")
            raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []
    write_text_atomic(tmp_path / "p" / "f.txt", "ok")
    assert (tmp_path / "p" / "f.txt").read_text() == "ok"


def test_file_names_must_be_plain(tmp_path):
    with pytest.raises(ValueError, match="plain file name"):
        write_folder_atomic(tmp_path / "o", {"../escape.txt": "x"})
    assert list(tmp_path.iterdir()) == []
