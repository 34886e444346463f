"""One deterministic case per failure group named in issue 14 (regression cases).

The random families may or may not hit a given group on a given seed; these cases
always do. Each has a ``group`` (the issue's wording) used in the catalogue.
"""

from __future__ import annotations

from typing import Any

from tests.fuzz.cases import DESIGNS, GAINS_TEXT, SCENARIOS, SHORT_HOVER, TASKS, WRENCH_CSV, finish, text_of, text_spec

S3Q = text_of(DESIGNS / "s3q-prototype.yaml")
RECT = text_of(TASKS / "s3q-rectangle.yaml")
CIRCLE = text_of(TASKS / "s2q-circle.yaml")
HOVER = text_of(TASKS / "s3q-hover.yaml")
EIGHT_YAML = text_of(TASKS / "s3q-figure-eight.yaml")
EIGHT_CSV = text_of(TASKS / "s3q-figure-eight.csv")
LAB = text_of(SCENARIOS / "s3q-rectangle-lab.yaml")
BIG = "1" + "0" * 400


def _sub(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def k(group: str, desc: str, argv: list[str], files: dict[str, str] | None = None, names: list[str] | None = None,
      fields: list[str] | None = None, chmod: dict[str, int] | None = None, dirs: dict[str, int] | None = None,
      **kw: Any) -> dict[str, Any]:  # fmt: skip
    cmd = argv[0] if argv[0] != "feasible-set" else "feasible-set " + argv[1]
    return finish({
        "family": "known", "group": group, "command": cmd, "description": f"[{group}] {desc}", "argv": argv,
        "files": {n: text_spec(t) for n, t in (files or {}).items()}, "chmod": chmod or {}, "dirs": dirs or {},
        "expect_names": names or [], "expect_fields": fields or [], **kw,
    })  # fmt: skip


def _design(desc: str, old: str, new: str, group: str, cmd: tuple[str, ...] = ("allocate", "--hover", "--json"),
            fields: list[str] | None = None, **kw: Any) -> dict[str, Any]:  # fmt: skip
    argv = [cmd[0], "{tmp}/d.yaml", *cmd[1:]] if cmd[0] != "feasible-set" else [*cmd[:2], "{tmp}/d.yaml", *cmd[2:]]
    return k(group, desc, argv, {"d.yaml": _sub(S3Q, old, new)}, ["d.yaml"], fields, **kw)


def _task(desc: str, src: str, old: str, new: str, group: str, design: str = "s3q-prototype",
          extra: tuple[str, ...] = ("--json",), fields: list[str] | None = None,
          **kw: Any) -> dict[str, Any]:  # fmt: skip
    return k(group, desc, ["certify-trajectory", design, "{tmp}/t.yaml", *extra], {"t.yaml": _sub(src, old, new)},
             ["t.yaml"], fields, **kw)  # fmt: skip


def _scen(desc: str, old: str, new: str, group: str, plant: str = "rigid", fields: list[str] | None = None
          ) -> dict[str, Any]:  # fmt: skip
    argv = ["simulate", "s3q-prototype", "s3q-hover", "--scenario", "{tmp}/sc.yaml", "--duration", "0.5", "--no-sets",
            "--out", "{tmp}/out", "--json", "--plant", plant]  # fmt: skip
    return k(group, desc, argv, {"sc.yaml": _sub(LAB, old, new)}, ["sc.yaml"], fields)


G_OVF = "integer too large for a float"
G_HUGE = "huge value reaches the trajectory/simulation unchecked"
G_WARN = "finite huge value triggers RuntimeWarnings"
G_OUT = "--out path problems"
G_PERM = "unreadable input"
G_DEEP = "deeply nested YAML"
G_KEY = "non-string mapping key"
G_RES = "no resource bound"
G_NAN = "NaN in simulate JSON / metrics.json"
G_INF = "Infinity in check-design / allocate JSON"
G_USAGE = "click usage error of several lines"
G_NL = "newline echoed verbatim"

CERT = ["certify-trajectory", "s3q-prototype", "s3q-rectangle"]
PERM_FILES = {"d.yaml": S3Q, "t.yaml": RECT, "sc.yaml": LAB, "g.yaml": GAINS_TEXT, "w.csv": WRENCH_CSV,
              "e.yaml": EIGHT_YAML, "s3q-figure-eight.csv": EIGHT_CSV, "short.yaml": SHORT_HOVER}  # fmt: skip
SIM_SHORT = ["--duration", "0.1", "--no-sets", "--out", "{tmp}/out"]

KNOWN: list[dict[str, Any]] = [
    _design("frame.mass := 10**400", "mass: 0.51", f"mass: {BIG}", G_OVF, fields=["mass"]),
    _design("q1 position x := 10**400", "[0.577350269, 0.0, 0.0]", f"[{BIG}, 0.0, 0.0]", G_OVF, fields=["position"]),
    _task("laps := 10**400", RECT, "laps: 1", f"laps: {BIG}", G_OVF, fields=["laps"]),
    _task("rectangle size := [1e308, 1]", RECT, "size: [2.0, 1.0]", "size: [1.0e+308, 1.0]", G_HUGE, fields=["size"]),
    _task(
        "rectangle center := 1e300",
        RECT,
        "center: [0.0, 0.0, -1.5]",
        "center: [1.0e+300, 0.0, -1.5]",
        G_HUGE,
        fields=["center"],
    ),  # fmt: skip
    _task(
        "circle radius := 1e308", CIRCLE, "radius: 0.5", "radius: 1.0e+308", G_HUGE, "s2q-prototype", fields=["radius"]
    ),  # fmt: skip
    _task(
        "hover position := 1e308",
        HOVER,
        "position: [0.0, 0.0, -1.5]",
        "position: [1.0e+308, 0.0, -1.5]",
        G_HUGE,
        fields=["position"],
    ),  # fmt: skip
    _task(
        "rectangle duration_s := 1e-300", RECT, "duration_s: 24.0", "duration_s: 1.0e-300", G_HUGE, fields=["duration"]
    ),  # fmt: skip
    _task(
        "rectangle duration_s := 1e300 (time-scale)",
        RECT,
        "duration_s: 24.0",
        "duration_s: 1.0e+300",
        G_HUGE,
        extra=("--json", "--samples", "50"),
        fields=["duration"],
    ),  # fmt: skip
    _design(
        "q1 position := [1e200, 0, 0]", "[0.577350269, 0.0, 0.0]", "[1.0e+200, 0.0, 0.0]", G_WARN, fields=["position"]
    ),  # fmt: skip
    _task(
        "rectangle center := [1e200, 0, -1.5]",
        RECT,
        "center: [0.0, 0.0, -1.5]",
        "center: [1.0e+200, 0.0, -1.5]",
        G_WARN,
        fields=["center"],
    ),  # fmt: skip
    k(
        G_OUT,
        "certify --out read-only folder",
        [*CERT, "--out", "{tmp}/ro"],
        names=["--out", "ro"],
        dirs={"ro": 0o755},
        chmod={"ro": 0o555},
    ),  # fmt: skip
    k(G_OUT, "certify --out an existing file", [*CERT, "--out", "{tmp}/x.txt"], {"x.txt": "x\n"}, ["--out", "x.txt"]),
    k(G_OUT, "certify --out nested missing path", [*CERT, "--out", "{tmp}/a/b/c"], names=["--out", "c"]),
    k(
        G_OUT,
        "certify --time-scale in a read-only cwd",
        [*CERT, "--time-scale", "--samples", "50"],
        names=["retimed", "--out", "cwd"],
        dirs={"cwd": 0o755},
        chmod={"cwd": 0o555},
    ),  # fmt: skip
    k(
        G_OUT,
        "feasible-set plot --out an existing folder",
        ["feasible-set", "plot", "s3q-prototype", "--out", "{tmp}/adir", "--directions", "16", "--refine", "0"],
        names=["--out", "adir"],
        dirs={"adir": 0o755},
    ),  # fmt: skip
    k(
        G_OUT,
        "feasible-set compute --out read-only",
        ["feasible-set", "compute", "s3q-prototype", "--directions", "16", "--refine", "0", "--out", "{tmp}/ro"],
        names=["--out", "ro"],
        dirs={"ro": 0o755},
        chmod={"ro": 0o555},
    ),  # fmt: skip
    k(
        G_OUT,
        "simulate --out an existing file",
        ["simulate", "s3q-prototype", "{tmp}/short.yaml", "--duration", "0.1", "--no-sets", "--out", "{tmp}/x.txt"],
        {"x.txt": "x\n", "short.yaml": SHORT_HOVER},
        ["--out", "x.txt"],
    ),  # fmt: skip
    k(
        G_PERM,
        "unreadable design",
        ["allocate", "{tmp}/d.yaml", "--hover"],
        PERM_FILES,
        ["d.yaml"],
        chmod={"d.yaml": 0},
    ),  # fmt: skip
    k(
        G_PERM,
        "unreadable task",
        ["certify-trajectory", "s3q-prototype", "{tmp}/t.yaml"],
        PERM_FILES,
        ["t.yaml"],
        chmod={"t.yaml": 0},
    ),  # fmt: skip
    k(
        G_PERM,
        "unreadable task CSV",
        ["certify-trajectory", "s3q-prototype", "{tmp}/e.yaml"],
        PERM_FILES,
        ["s3q-figure-eight.csv"],
        chmod={"s3q-figure-eight.csv": 0},
    ),  # fmt: skip
    k(
        G_PERM,
        "unreadable scenario",
        ["simulate", "s3q-prototype", "{tmp}/short.yaml", "--scenario", "{tmp}/sc.yaml", *SIM_SHORT],
        PERM_FILES,
        ["sc.yaml"],
        chmod={"sc.yaml": 0},
    ),  # fmt: skip
    k(
        G_PERM,
        "unreadable gains",
        ["simulate", "s3q-prototype", "{tmp}/short.yaml", "--gains", "{tmp}/g.yaml", *SIM_SHORT],
        PERM_FILES,
        ["g.yaml"],
        chmod={"g.yaml": 0},
    ),  # fmt: skip
    k(
        G_PERM,
        "unreadable wrench CSV",
        [
            "feasible-set",
            "plot",
            "s3q-prototype",
            "--out",
            "{tmp}/f.png",
            "--wrenches",
            "{tmp}/w.csv",
            "--directions",
            "16",
            "--refine",
            "0",
        ],
        PERM_FILES,
        ["w.csv"],
        chmod={"w.csv": 0},
    ),  # fmt: skip
    _design("design gravity := 5000-deep list", "gravity: 9.81", "gravity: " + "[" * 5000 + "]" * 5000, G_DEEP),
    _task(
        "task trajectory.center := 5000-deep list",
        RECT,
        "center: [0.0, 0.0, -1.5]",
        "center: " + "[" * 5000 + "]" * 5000,
        G_DEEP,
    ),  # fmt: skip
    _scen(
        "scenario controller := 5000-deep mapping",
        "controller: {k_x: 30, k_r: 12, k_v: 8, eta: [1.0, 1.1, 1.2]}",
        "controller: " + "{a: " * 3000 + "1" + "}" * 3000,
        G_DEEP,
    ),  # fmt: skip
    _design("design top-level key 1", "gravity: 9.81", "gravity: 9.81\n1: 2", G_KEY),
    _task("task trajectory key null", RECT, "  laps: 1", "  laps: 1\n  null: 2", G_KEY),
    _scen("scenario sensor key [1, 2]", "sensor: {", "sensor: {[1, 2]: 3, ", G_KEY),
    _task("laps := 1e9", RECT, "laps: 1", "laps: 1000000000", G_RES, fields=["laps"]),
    k(G_RES, "--samples 4000000", [*CERT, "--samples", "4000000", "--json"], names=["--samples"]),
    k(G_RES, "--rate 1e9", [*CERT, "--rate", "1e9", "--json"], names=["--rate"]),
    k(
        G_RES,
        "--grid 10000000",
        [*CERT, "--time-optimal", "--grid", "10000000", "--out", "{tmp}/out"],
        names=["--grid"],
    ),  # fmt: skip
    k(G_RES, "--grid 1e7", [*CERT, "--time-optimal", "--grid", "1e7"], names=["--grid"]),
    k(G_RES, "50 MB task file", ["certify-trajectory", "s3q-prototype", "{tmp}/big.yaml"], names=["big.yaml"]),
    _design(
        "joint_range_deg := 1e-6 with --time-scale",
        "joint_range_deg: 32",
        "joint_range_deg: 1.0e-6",
        G_RES,
        cmd=("certify-trajectory", "s3q-rectangle", "--time-scale", "--out", "{tmp}/out"),
    ),  # fmt: skip
    k(
        G_RES,
        "--directions 100000000",
        ["feasible-set", "compute", "s3q-prototype", "--directions", "100000000"],
        names=["--directions"],
    ),  # fmt: skip
    k(
        G_RES,
        "--refine 100000",
        ["feasible-set", "compute", "s3q-prototype", "--directions", "16", "--refine", "100000"],
        names=["--refine"],
    ),  # fmt: skip
    k(
        G_RES,
        "simulate --duration 1e9",
        ["simulate", "s3q-prototype", "s3q-hover", "--duration", "1e9", "--no-sets", "--out", "{tmp}/out"],
        names=["--duration"],
    ),  # fmt: skip
    k(
        G_RES,
        "feasible-set plot --dpi 100000",
        [
            "feasible-set",
            "plot",
            "s3q-prototype",
            "--out",
            "{tmp}/f.png",
            "--directions",
            "16",
            "--refine",
            "0",
            "--dpi",
            "100000",
        ],
        names=["--dpi"],
    ),  # fmt: skip
    _scen("disturbance.force_std := 1e300", "force_std: 0.3", "force_std: 1.0e+300", G_NAN),
    _scen("mismatch.inertia_scale := 1e-300", "inertia_scale: 1.2", "inertia_scale: 1.0e-300", G_NAN),
    _scen(
        "low_level.bandwidth := 1e300 (quadrotors plant)",
        "bandwidth: 20",
        "bandwidth: 1.0e+300",
        G_NAN,
        plant="quadrotors",
    ),  # fmt: skip
    _scen("mismatch.mass_scale := 1e-300", "mass_scale: 1.05", "mass_scale: 1.0e-300", G_NAN),
    _design(
        "max_thrust := 1e300 (check-design)",
        "max_thrust: 11.8",
        "max_thrust: 1.0e+300",
        G_INF,
        cmd=("check-design", "--json"),
    ),  # fmt: skip
    _design(
        "max_thrust := 1e-300 (check-design)",
        "max_thrust: 11.8",
        "max_thrust: 1.0e-300",
        G_INF,
        cmd=("check-design", "--json"),
    ),  # fmt: skip
    k(
        G_INF,
        "allocate --wrench 0 0 -1e300 0 0 0",
        ["allocate", "s3q-prototype", "--wrench", "0", "0", "-1e300", "0", "0", "0", "--json"],
        names=["--wrench"],
    ),  # fmt: skip
    k(
        G_INF,
        "allocate --wrench 1e200 ... (socp)",
        ["allocate", "s3q-prototype", "--wrench", "1e200", "0", "0", "0", "0", "0", "--json", "--solver", "socp"],
        names=["--wrench"],
    ),  # fmt: skip
    _design("max_thrust := 1e300 (allocate)", "max_thrust: 11.8", "max_thrust: 1.0e+300", G_INF),
    k(G_USAGE, "--samples abc", [*CERT, "--samples", "abc"], names=["--samples"]),
    k(G_USAGE, "unknown option", ["allocate", "s3q-prototype", "--hover", "--bogus"], names=["--bogus"]),
    k(G_USAGE, "missing argument", ["certify-trajectory", "s3q-prototype"], names=["task", "TASK"]),
    k(G_USAGE, "--samples without a value", [*CERT, "--samples"], names=["--samples"]),
    _design(
        "design unknown key with a newline", "gravity: 9.81", 'gravity: 9.81\n"bad\\nkey": 1', G_NL, newline_input=True
    ),  # fmt: skip
    _task("task unknown key with a newline", RECT, "  laps: 1", '  laps: 1\n  "x\\ny": 1', G_NL, newline_input=True),
    k(
        G_NL,
        "design path with a newline",
        ["allocate", "{tmp}/a\nb.yaml", "--hover"],
        names=["b.yaml"],
        newline_input=True,
    ),  # fmt: skip
    k(
        G_NL,
        "--solver with a newline",
        ["allocate", "s3q-prototype", "--hover", "--solver", "a\nb"],
        names=["--solver"],
        newline_input=True,
    ),  # fmt: skip
    k(
        G_NL,
        "design name with a newline (check-design)",
        ["check-design", "{tmp}/d.yaml", "--json"],
        {"d.yaml": _sub(S3Q, "name: s3q-prototype", 'name: "a\\nb"')},
        ["d.yaml"],
        newline_input=True,
    ),  # fmt: skip
]

# the 50 MB file is generated in the worker, not shipped in the case
for _c in KNOWN:
    if _c["description"].endswith("50 MB task file"):
        _c["files"]["big.yaml"] = {"repeat": [HOVER + "reference_points:\n", "  - [0.0, 0.0, -1.5]\n", 2_300_000, ""]}
