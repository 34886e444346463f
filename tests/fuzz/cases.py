"""Fuzz cases: hostile variants of the bundled inputs and of every command's options.

A case is a plain JSON-able dict (see :mod:`tests.fuzz._worker`): the files to create
in the case's private folder, the ``argv`` (``{tmp}`` = that folder), and what an exit-2
message must name (``expect_names``: the file or option; ``expect_fields``: the field).
The strategies below draw one case each; the test modules collect them with hypothesis
(seeded) and run them through :class:`tests.fuzz.driver.Worker`.
"""

from __future__ import annotations

import hashlib
import json
import random
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

import yaml
from hypothesis import strategies as st

from tests.fuzz.mutate import b64, csv_mutation, raw_mutation, render, tree_mutation

REPO = Path(__file__).resolve().parents[2]
DESIGNS = REPO / "designs"
TASKS = DESIGNS / "tasks"
SCENARIOS = DESIGNS / "scenarios"

GAINS_TEXT = "# gains file written by the fuzz suite\nk_x: 30\nk_r: 12\nk_v: 8\neta: [1.0, 1.1, 1.2]\n"
SHORT_HOVER = (
    "name: fuzz-short-hover\npoint: com\nattitude: {yaw_deg: 0, pitch_deg: 0, roll_deg: 0}\n"
    "trajectory:\n  primitive: hover\n  position: [0.0, 0.0, -1.5]\n  duration_s: 0.3\n"
)
WRENCH_CSV = "t,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3\n" + "".join(
    f"{0.1 * i:.2f},{0.5 * (i % 3) - 0.5:.3f},{0.2 * (i % 2):.3f},-22.66,{0.1 * (i % 4):.3f},0,0\n" for i in range(20)
)

# a one-candidate sweep and a two-evaluation optimisation (designs/sweeps has the full-size ones)
SWEEP = """name: fuzz-sweep
base: s3q-prototype
frame_model: {hub_mass_kg: 0.15, arm_mass_kg_per_m: 0.35}
parameters:
  polygon.n: {values: [3]}
  polygon.circumradius_m: {values: [0.6]}
constraints:
  - max_payload_kg >= 0.5
objectives:
  - maximize: hover_margin
best: 1
"""
OPTIMIZE = """name: fuzz-optimize
base: s3q-prototype
frame_model: {hub_mass_kg: 0.15, arm_mass_kg_per_m: 0.35}
parameters:
  polygon.n: {values: [3]}
  polygon.circumradius_m: {bounds: [0.4, 0.8]}
constraints:
  - max_payload_kg >= 0.5
objectives:
  - minimize: mass_kg
optimizer: {seed: 0, maxiter: 1, popsize: 1}
"""


@cache
def text_of(path: Path) -> str:
    return path.read_text(encoding="utf-8")


@cache
def tree_of(path: Path) -> Any:
    return yaml.safe_load(text_of(path))


def design_files() -> list[Path]:
    return sorted(DESIGNS.glob("*.yaml"))


def task_files() -> list[Path]:
    return sorted(TASKS.glob("*.yaml"))


def scenario_files() -> list[Path]:
    return sorted(SCENARIOS.glob("*.yaml"))


def design_for(task_or_scenario: str) -> str:
    """The bundled design a bundled task/scenario is meant for."""
    return "s2q-prototype" if task_or_scenario.startswith("s2q") else "s3q-prototype"


def finish(case: dict[str, Any]) -> dict[str, Any]:
    """Add the case id (a hash of what it runs)."""
    blob = json.dumps([case["argv"], case.get("files", {}), case.get("chmod", {})], sort_keys=True)
    case["id"] = case["family"] + "-" + hashlib.sha1(blob.encode()).hexdigest()[:10]
    case.setdefault("files", {})
    return case


def seeded(make: Callable[..., dict[str, Any]], *args: Any) -> st.SearchStrategy[dict[str, Any]]:
    """A hypothesis strategy of cases: hypothesis draws a 64-bit seed, ``make(Random(seed), *args)`` the case.

    Choices inside a case are uniform (``random.Random``), so every key, value and
    option is equally likely; hypothesis supplies the seeded, reproducible sequence.
    """
    return st.integers(0, 2**64 - 1).map(lambda s: make(random.Random(s), *args))


def text_spec(s: str) -> dict[str, str]:
    return {"text": s}


# ----------------------------------------------------------------------------- file mutations


def mutated_yaml(rnd: random.Random, src: Path, fname: str) -> tuple[dict[str, Any], str, list[str], bool]:
    """(file spec, label, field tokens, newline in input) for one mutation of a YAML file."""
    if rnd.randint(0, 9) < 8:
        m = tree_mutation(rnd, tree_of(src))
        return text_spec(render(m)), f"{src.name}: {m.label}", m.fields, m.newline
    data, label = raw_mutation(rnd, text_of(src))
    return b64(data), f"{src.name}: {label}", [], False


def design_case(rnd: random.Random, command: str) -> dict[str, Any]:
    src = rnd.choice(design_files())
    fname = f"mut-{src.stem}.yaml"
    spec, label, fields, nl = mutated_yaml(rnd, src, fname)
    f = "{tmp}/" + fname
    if command == "allocate":
        argv = ["allocate", f, "--hover", "--json"]
    elif command == "check-design":
        argv = ["check-design", f, "--json"]
    else:
        argv = ["feasible-set", "compute", f, "--json", "--directions", "16", "--refine", "0"]
    return finish({
        "family": "design", "command": argv[0] if argv[0] != "feasible-set" else "feasible-set compute",
        "description": label, "argv": argv, "files": {fname: spec},
        "expect_names": [fname], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip


def task_case(rnd: random.Random) -> dict[str, Any]:
    src = rnd.choice(task_files())
    fname = f"mut-{src.stem}.yaml"
    spec, label, fields, nl = mutated_yaml(rnd, src, fname)
    files = {fname: spec}
    if src.stem == "s3q-figure-eight":
        files["s3q-figure-eight.csv"] = text_spec(text_of(TASKS / "s3q-figure-eight.csv"))
    argv = ["certify-trajectory", design_for(src.stem), "{tmp}/" + fname, "--json"]
    return finish({
        "family": "task", "command": "certify-trajectory", "description": label, "argv": argv, "files": files,
        "expect_names": [fname], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip


def csv_task_case(rnd: random.Random) -> dict[str, Any]:
    data, label, nl = csv_mutation(rnd, text_of(TASKS / "s3q-figure-eight.csv"))
    yml = text_of(TASKS / "s3q-figure-eight.yaml").replace("csv: s3q-figure-eight.csv", "csv: mut-eight.csv")
    argv = ["certify-trajectory", "s3q-prototype", "{tmp}/eight.yaml", "--json"]
    return finish({
        "family": "task csv", "command": "certify-trajectory", "description": f"s3q-figure-eight.csv: {label}",
        "argv": argv, "files": {"eight.yaml": text_spec(yml), "mut-eight.csv": b64(data)},
        "expect_names": ["mut-eight.csv"], "expect_fields": [], "newline_input": nl,
    })  # fmt: skip


def wrench_csv_case(rnd: random.Random) -> dict[str, Any]:
    data, label, nl = csv_mutation(rnd, WRENCH_CSV)
    argv = ["feasible-set", "plot", "s3q-prototype", "--out", "{tmp}/out/fig.png", "--wrenches", "{tmp}/w.csv",
            "--directions", "16", "--refine", "0", "--dpi", "20"]  # fmt: skip
    return finish({
        "family": "wrench csv", "command": "feasible-set plot", "description": f"wrench CSV: {label}",
        "argv": argv, "files": {"w.csv": b64(data)}, "dirs": {"out": 0o755},
        "expect_names": ["w.csv"], "expect_fields": [], "newline_input": nl,
    })  # fmt: skip


def scenario_case(rnd: random.Random) -> dict[str, Any]:
    src = rnd.choice(scenario_files())
    fname = f"mut-{src.stem}.yaml"
    spec, label, fields, nl = mutated_yaml(rnd, src, fname)
    design = design_for(src.stem)
    task = "s2q-hover" if design.startswith("s2q") else "s3q-hover"
    plant = "quadrotors" if ("low_level" in label or rnd.randint(0, 3) == 0) else "rigid"
    argv = ["simulate", design, task, "--scenario", "{tmp}/" + fname, "--no-sets", "--out", "{tmp}/out", "--json",
            "--plant", plant]  # fmt: skip
    if not label.split(": ", 1)[-1].startswith("duration"):
        argv += ["--duration", "0.1"]
    return finish({
        "family": "scenario", "command": "simulate", "description": label, "argv": argv, "files": {fname: spec},
        "expect_names": [fname], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip


def gains_case(rnd: random.Random) -> dict[str, Any]:
    doc = yaml.safe_load(GAINS_TEXT)
    if rnd.randint(0, 9) < 8:
        m = tree_mutation(rnd, doc)
        spec, label, fields, nl = text_spec(render(m)), m.label, m.fields, m.newline
    else:
        data, label = raw_mutation(rnd, GAINS_TEXT)
        spec, fields, nl = b64(data), [], False
    argv = ["simulate", "s3q-prototype", "s3q-hover", "--gains", "{tmp}/gains.yaml", "--duration", "0.1",
            "--no-sets", "--out", "{tmp}/out", "--json"]  # fmt: skip
    return finish({
        "family": "gains", "command": "simulate", "description": f"gains.yaml: {label}", "argv": argv,
        "files": {"gains.yaml": spec}, "expect_names": ["gains.yaml"], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip


@cache
def _sweep_tree() -> Any:
    return yaml.safe_load(SWEEP)


def sweep_case(rnd: random.Random) -> dict[str, Any]:
    """A mutated one-candidate sweep file through ``design sweep --workers 0``."""
    if rnd.randint(0, 9) < 8:
        m = tree_mutation(rnd, _sweep_tree())
        spec, label, fields, nl = text_spec(render(m)), m.label, m.fields, m.newline
    else:
        data, label = raw_mutation(rnd, SWEEP)
        spec, fields, nl = b64(data), [], False
    argv = ["design", "sweep", "{tmp}/sweep.yaml", "--out", "{tmp}/out", "--workers", "0"]
    return finish({
        "family": "sweep", "command": "design sweep", "description": f"sweep.yaml: {label}", "argv": argv,
        "files": {"sweep.yaml": spec}, "expect_names": ["sweep.yaml"], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip


def uncertainty_case(rnd: random.Random) -> dict[str, Any]:
    """A mutated uncertainty file (the bundled one with every key) through ``check-design --uncertainty``."""
    src = DESIGNS / "uncertainty" / "field-conditions.yaml"
    spec, label, fields, nl = mutated_yaml(rnd, src, "u.yaml")
    argv = ["check-design", "s3q-prototype", "--uncertainty", "{tmp}/u.yaml", "--json"]
    return finish({
        "family": "uncertainty", "command": "check-design", "description": label, "argv": argv,
        "files": {"u.yaml": spec}, "expect_names": ["u.yaml"], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip
