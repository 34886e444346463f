"""Fuzz cases of scenario ``faults``, ``payload`` and ``thrust_scale`` (issue 20): bad fault entries and mutations.

Two families through ``simulate s3q-prototype s3q-hover --scenario F --duration 0.2``:

* ``fault entries``: the valid scenario :data:`SCENARIO` with one entry made hostile by a targeted
  change (:data:`BAD_ENTRIES`: an unknown quadrotor, a time outside the run, a negative delay, a
  scale outside (0, 1], an unknown mode, a quadrotor failing twice, ...), which must exit 2 with one
  line naming the file and ``faults``, ``payload`` or ``thrust_scale``; and some valid variants,
  which must give a verdict;
* ``fault scenario``: the generic mutations of :mod:`tests.fuzz.mutate` on the same file.
"""

from __future__ import annotations

import random
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any

import yaml

from tests.fuzz.cases import finish, mutated_yaml, text_spec

#: A valid scenario of 1 s with every fault mode, a payload and a thrust scale (run for 0.2 s).
SCENARIO = """\
name: fuzz-faults
duration: 1.0
faults:
  - {quadrotor: q1, at: 0.1, mode: weak, thrust_scale: 0.8, detected_after: 0.02}
  - {quadrotor: q2, at: 0.15, mode: stuck, detected_after: 0.0}
  - {quadrotor: q3, at: 0.5, mode: dead}
payload: {mass_kg: 0.2, com_m: [0.02, 0.0, 0.01]}
thrust_scale: 0.97
"""

#: (label, path into the document, new value, field token the error must name); None deletes the key.
BAD_ENTRIES: tuple[tuple[str, tuple[Any, ...], Any, str], ...] = (
    ("unknown quadrotor q4", ("faults", 0, "quadrotor"), "q4", "faults[0].quadrotor"),
    ("unknown quadrotor q0", ("faults", 1, "quadrotor"), "q0", "faults[1].quadrotor"),
    ("quadrotor by number", ("faults", 0, "quadrotor"), 1, "faults[0].quadrotor"),
    ("quadrotor name x1", ("faults", 2, "quadrotor"), "x1", "faults[2].quadrotor"),
    ("quadrotor q999999999", ("faults", 2, "quadrotor"), "q999999999", "faults[2].quadrotor"),
    ("quadrotor twice", ("faults", 1, "quadrotor"), "q1", "faults[1].quadrotor"),
    ("quadrotor missing", ("faults", 0, "quadrotor"), None, "faults[0].quadrotor"),
    ("time negative", ("faults", 0, "at"), -0.1, "faults[0].at"),
    ("time at the end", ("faults", 2, "at"), 1.0, "faults[2].at"),
    ("time after the end", ("faults", 1, "at"), 7.5, "faults[1].at"),
    ("time nan", ("faults", 1, "at"), float("nan"), "faults[1].at"),
    ("time 1e400", ("faults", 1, "at"), "1e400", "faults[1].at"),
    ("time a string", ("faults", 0, "at"), "soon", "faults[0].at"),
    ("delay negative", ("faults", 0, "detected_after"), -0.01, "faults[0].detected_after"),
    ("delay -inf", ("faults", 1, "detected_after"), float("-inf"), "faults[1].detected_after"),
    ("delay a list", ("faults", 1, "detected_after"), [0.1], "faults[1].detected_after"),
    ("scale 0", ("faults", 0, "thrust_scale"), 0, "faults[0].thrust_scale"),
    ("scale 1.5", ("faults", 0, "thrust_scale"), 1.5, "faults[0].thrust_scale"),
    ("scale negative", ("faults", 0, "thrust_scale"), -0.5, "faults[0].thrust_scale"),
    ("scale missing for weak", ("faults", 0, "thrust_scale"), None, "faults[0].thrust_scale"),
    ("scale on dead", ("faults", 2, "thrust_scale"), 0.5, "faults[2].thrust_scale"),
    ("mode unknown", ("faults", 2, "mode"), "exploded", "faults[2].mode"),
    ("mode null", ("faults", 2, "mode"), None, "faults[2].mode"),
    ("unknown key", ("faults", 1, "when"), 0.3, "faults[1].when"),
    ("faults a mapping", ("faults",), {"quadrotor": "q1"}, "faults"),
    ("entry a string", ("faults", 1), "q2 dead", "faults[1]"),
    ("global scale 0", ("thrust_scale",), 0.0, "thrust_scale"),
    ("global scale 2", ("thrust_scale",), 2.0, "thrust_scale"),
    ("payload mass negative", ("payload", "mass_kg"), -1.0, "payload.mass_kg"),
    ("payload com short", ("payload", "com_m"), [0.0, 0.0], "payload.com_m"),
)

#: Valid variants: (label, path, new value); they must give a verdict (exit 0 or 1).
GOOD_ENTRIES: tuple[tuple[str, tuple[Any, ...], Any], ...] = (
    ("scale exactly 1", ("faults", 0, "thrust_scale"), 1.0),
    ("delay 0", ("faults", 2, "detected_after"), 0.0),
    ("fault at 0", ("faults", 2, "at"), 0.0),
    ("no payload mass", ("payload", "mass_kg"), 0.0),
    ("tiny scale", ("faults", 0, "thrust_scale"), 1e-6),
    ("all dead at once", ("faults", 0, "mode"), "dead"),
)


def _doc() -> Any:
    return yaml.safe_load(SCENARIO)


def _set(doc: Any, path: tuple[Any, ...], value: Any) -> Any:
    node = doc
    for key in path[:-1]:
        node = node[key]
    if value is None and isinstance(node, dict):
        node.pop(path[-1], None)
    elif path[-1] == "thrust_scale" and path[0] == "faults" and value is not None:
        node[path[-1]] = value
    else:
        node[path[-1]] = value
    return doc


def _render(doc: Any) -> str:
    text = yaml.safe_dump(doc, sort_keys=False)
    return text.replace("'1e400'", "1e400")  # a number too large for a float, as a YAML number


def _argv(fname: str) -> list[str]:
    return ["simulate", "s3q-prototype", "s3q-hover", "--scenario", "{tmp}/" + fname, "--duration", "0.2",
            "--no-sets", "--out", "{tmp}/out", "--json"]  # fmt: skip


def fault_entry_case(rnd: random.Random) -> dict[str, Any]:
    """One bad fault entry (exit 2 naming it) or, one time in eight, a valid variant (a verdict)."""
    fname = "faults.yaml"
    doc = _doc()
    if rnd.randint(0, 7) == 0:
        label, path, value = rnd.choice(GOOD_ENTRIES)
        if label == "all dead at once":
            for entry in doc["faults"]:
                entry["mode"] = "dead"
                entry.pop("thrust_scale", None)
        else:
            _set(doc, path, value)
        fields: list[str] = []
    else:
        label, path, value, field = rnd.choice(BAD_ENTRIES)
        _set(doc, path, value)
        fields = [field]
    return finish({
        "family": "fault entries", "command": "simulate", "description": f"{fname}: {label}", "argv": _argv(fname),
        "files": {fname: text_spec(_render(doc))}, "expect_names": [fname] if fields else [], "expect_fields": fields,
        "newline_input": False,
    })  # fmt: skip


def fault_scenario_case(rnd: random.Random) -> dict[str, Any]:
    """A generic mutation (:mod:`tests.fuzz.mutate`) of the fault scenario."""
    fname = "mut-faults.yaml"
    with TemporaryDirectory() as tmp:
        src = Path(tmp) / fname
        src.write_text(SCENARIO, encoding="utf-8")
        spec, label, fields, nl = mutated_yaml(rnd, src, fname)
    return finish({
        "family": "fault scenario", "command": "simulate", "description": label, "argv": _argv(fname),
        "files": {fname: spec}, "expect_names": [fname], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip
