"""Fixed cases on the edge designs of issue 22 (tests/edge_designs.py): every command on each of them.

These are well-formed designs at the edges of the design space (cannot hover by 1 %, hover at
exactly the limit, 1 g frames, 50 quadrotors on a 0.1 mm circle or in a line, kilometre positions,
1000 g). Besides the contract of every case, each carries ``forbid_exit``: [3], so "could not
decide" is a violation here (issue 22: every command gives an answer or a documented refusal).
"""

from __future__ import annotations

from typing import Any

from tests.edge_designs import EDGE_DESIGNS
from tests.fuzz.cases import SHORT_HOVER, finish, text_spec

G_EDGE = "edge design (issue 22)"
D = "{tmp}/d.yaml"
_SWEEP = """name: fuzz-edge-sweep
base: d.yaml
parameters:
  design.gravity: {{values: [{gravity}]}}
metrics: [hover_margin]
constraints:
  - max_payload_kg >= 0
best: 1
"""
_OPTIMIZE = """name: fuzz-edge-optimize
base: d.yaml
parameters:
  design.defaults.max_thrust: {{bounds: [{lo}, {hi}]}}
constraints:
  - max_payload_kg >= 0
objectives:
  - maximize: hover_margin
optimizer: {{seed: 0, maxiter: 1, popsize: 1}}
"""
_FS = ["--directions", "16", "--refine", "0"]

#: (command label, argv with D for the design file, extra files)
_COMMANDS: list[tuple[str, list[str], dict[str, str]]] = [
    ("allocate", ["allocate", D, "--hover", "--json"], {}),
    ("check-design", ["check-design", D, "--json"], {}),
    ("feasible-set compute", ["feasible-set", "compute", D, "--json", *_FS], {}),
    ("feasible-set plot", ["feasible-set", "plot", D, "--out", "{tmp}/out/f.png", *_FS, "--dpi", "20"], {}),
    (
        "certify-trajectory",
        ["certify-trajectory", D, "s3q-rectangle", "--time-scale", "--json", "--out", "{tmp}/c"],
        {},
    ),
    (
        "certify-trajectory",
        ["certify-trajectory", D, "s3q-rectangle", "--time-optimal", "--grid", "60", "--json", "--out", "{tmp}/t"],
        {},
    ),
    (
        "simulate",
        ["simulate", D, "{tmp}/short.yaml", "--duration", "0.1", "--no-sets", "--out", "{tmp}/s", "--json"],
        {"short.yaml": SHORT_HOVER},
    ),
    ("run", ["run", D, "{tmp}/short.yaml", "--out", "{tmp}/r"], {"short.yaml": SHORT_HOVER}),
    ("export mjcf", ["export", "mjcf", D, "--out", "{tmp}/m.xml"], {}),
    ("compare", ["compare", D, "s3q-prototype", "--directions", "16"], {}),
    ("design sweep", ["design", "sweep", "{tmp}/sweep.yaml", "--out", "{tmp}/sw", "--workers", "0"], {}),
    ("design optimize", ["design", "optimize", "{tmp}/opt.yaml", "--out", "{tmp}/op", "--workers", "0"], {}),
]
# every allocation solver (exit 2 where it cannot handle the design: barrier on rank 5)
_COMMANDS += [
    ("allocate", ["allocate", D, "--hover", "--json", "--solver", solver], {}) for solver in ("socp", "barrier", "dual")
]
_COMMANDS += [
    (
        "certify-trajectory",
        ["certify-trajectory", D, "s3q-rectangle", "--time-scale", "--json", "--solver", solver, "--out", "{tmp}/c"]
        + (["--samples", "300"] if solver == "socp" else []),  # cvxpy per sample: the fast solvers take every sample
        {},
    )
    for solver in ("socp", "barrier", "dual")
]


def _thrust(text: str) -> float:
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("max_thrust:"))
    return float(line.split(":", 1)[1])


def _gravity(text: str) -> float:
    return float(next(ln for ln in text.splitlines() if ln.startswith("gravity:")).split(":", 1)[1])


def _case(key: str, text: str, label: str, argv: list[str], extra: dict[str, str]) -> dict[str, Any]:
    files = {"d.yaml": text, **extra}
    if label == "design sweep":
        files["sweep.yaml"] = _SWEEP.format(gravity=repr(_gravity(text)))
    if label == "design optimize":
        t = _thrust(text)
        files["opt.yaml"] = _OPTIMIZE.format(lo=repr(0.5 * t), hi=repr(t))
    what = label + "".join(f" {o}" for o in ("--time-scale", "--time-optimal") if o in argv)
    names = ["d.yaml", "sweep.yaml", "opt.yaml", "short.yaml", "s3q-rectangle"]
    if "--solver" in argv:  # a solver that cannot handle the design is refused by the option's name
        what += " --solver " + argv[argv.index("--solver") + 1]
        names.append("solver")
    return finish({
        "family": "edge", "group": G_EDGE, "command": label, "description": f"[edge] {key}: {what}", "argv": argv,
        "files": {n: text_spec(t) for n, t in files.items()}, "chmod": {}, "dirs": {"out": 0o755},
        "expect_names": names, "expect_fields": [],
        "forbid_exit": [3],
    })  # fmt: skip


#: One case per (edge design, command).
EDGE: list[dict[str, Any]] = [
    _case(key, make(), label, argv, extra) for key, make in EDGE_DESIGNS.items() for label, argv, extra in _COMMANDS
]
