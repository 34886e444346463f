"""One CSV home: ``smqtool.io.tables`` formats and parses CSV text; the sweep tables go through it (issue 23)."""

from __future__ import annotations

import re
from pathlib import Path

import smqtool.io as io_pkg
from smqtool.io.sweep_table import append_row, read_table, write_table
from smqtool.io.tables import csv_line, parse_csv_text, rows_csv_text

CELLS = ["1", "a,b", 'say "hi"', ""]


def test_only_tables_imports_csv_in_the_file_layer():
    folder = Path(io_pkg.__file__).parent
    users = sorted(p.name for p in folder.glob("*.py") if re.search(r"^\s*(import|from) csv\b", p.read_text(), re.M))
    assert users == ["tables.py"]


def test_lines_keep_their_terminators_and_quoting():
    assert csv_line(CELLS) == '1,"a,b","say ""hi""",\n'  # the sweep tables' lines
    assert rows_csv_text(["h1", "h2"], [["x", "y"]]) == "h1,h2\r\nx,y\r\n"  # certify's CSV: the csv module's dialect
    assert parse_csv_text(csv_line(CELLS) + csv_line(["z"])) == [CELLS, ["z"]]


def test_sweep_table_round_trip_and_torn_last_line(tmp_path):
    head = ["candidate", "key", "note", "x"]
    p = write_table(tmp_path / "t.csv", head, [CELLS])
    assert p.read_bytes() == b'candidate,key,note,x\n1,"a,b","say ""hi""",\n'
    append_row(p, head, ["2", "k", "", "3.5"])
    with p.open("a") as f:
        f.write("3,torn")  # an interrupted append: no newline
    assert read_table(p) == (head, [CELLS, ["2", "k", "", "3.5"]])
    q = tmp_path / "new.csv"
    append_row(q, head, ["0", "k", "n", "1"])  # a new file gets its header first
    assert q.read_text() == "candidate,key,note,x\n0,k,n,1\n"
