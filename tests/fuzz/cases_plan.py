"""Fuzz cases of ``smqtool plan`` (issue 21): mutated route files, against the contract.

A small route (two short legs, a corridor of two boxes) is mutated with the file mutations of
:mod:`tests.fuzz.cases`; a mutation that leaves it valid plans it (about 1-2 s), one that breaks
it must exit 2 with one line naming the file and the field. ``plan``'s options get hostile values
by the option machinery of :mod:`tests.fuzz.options` (:data:`PLAN`).
"""

from __future__ import annotations

import random
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any

import yaml

from tests.fuzz.cases import finish, mutated_yaml, text_spec
from tests.fuzz.options import Command, Opt, option_case

#: A route of three points with a box corridor and every optional key.
ROUTE = """\
name: fuzz-route
description: two short legs with a corner in a box corridor
point: com
attitude: level
points:
  - position: [0.0, 0.0, -1.5]
  - {position: [0.6, 0.0, -1.5], tolerance_m: 0.1, stop: false}
  - position: [0.6, 0.5, -1.5]
corridor:
  - {min: [-0.3, -0.3, -1.8], max: [0.9, 0.3, -1.2]}
  - {min: [0.3, -0.3, -1.8], max: [0.9, 0.8, -1.2]}
limits: {max_speed_mps: 3.0, max_angular_rate_dps: 180, safety: 0.1}
"""


#: ``plan``'s options and arguments (the entry tests/fuzz/options.py's table needs too: see the report).
PLAN = Command(
    "plan",
    ("plan", "s3q-prototype", "{tmp}/r.yaml", "--out", "{tmp}/outdir"),
    (
        Opt("<design>", "positional-design"),
        Opt("<route>", "positional-task"),
        Opt("--out", "out-dir"),
        Opt("--json", "flag"),
        Opt("--uncertainty", "in"),
        Opt("--dpi", "int"),
    ),
    weight=1,
)


def plan_option_case(rnd: random.Random) -> dict[str, Any]:
    """A ``plan`` invocation of the small route with one or two hostile option values."""
    case = option_case(rnd, PLAN)
    case["files"]["r.yaml"] = text_spec(ROUTE)
    case["family"] = "plan options"
    return finish(case)


def plan_route_case(rnd: random.Random) -> dict[str, Any]:
    """A mutated route file through ``plan s3q-prototype ROUTE --json``."""
    with TemporaryDirectory() as tmp:
        src = Path(tmp) / "r.yaml"
        src.write_text(ROUTE, encoding="utf-8")
        spec, label, fields, nl = mutated_yaml(rnd, src, "r.yaml")
    argv = ["plan", "s3q-prototype", "{tmp}/r.yaml", "--out", "{tmp}/out", "--json"]
    return finish({
        "family": "plan route", "command": "plan", "description": label, "argv": argv,
        "files": {"r.yaml": spec}, "expect_names": ["r.yaml"], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip


def valid_route() -> dict[str, Any]:
    """The unmutated route, parsed (the family starts from a valid input)."""
    doc = yaml.safe_load(ROUTE)
    assert isinstance(doc, dict)
    return doc


__all__ = ["PLAN", "ROUTE", "plan_option_case", "plan_route_case", "valid_route"]
