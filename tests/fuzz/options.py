"""Option fuzzing: every command's options and arguments with hostile values.

:data:`COMMANDS` lists, per command, a fast valid base invocation and each option
with its kind; :func:`option_case` draws a base invocation with one or two options
replaced by a value from the pool of that kind (out-of-range numbers, huge counts,
non-finite floats, unknown choices, bad paths: read-only folder, existing file,
nested missing path, folder where a file is expected, unreadable file...).
``tests/fuzz/test_fuzz_options.py`` checks that this table covers every option the
CLI has (so a new option cannot go unfuzzed).
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import Any

from tests.fuzz.cases import DESIGNS, GAINS_TEXT, OPTIMIZE, SHORT_HOVER, SWEEP, WRENCH_CSV, finish, text_of, text_spec

INT_VALUES = ["0", "-1", "1", "2", "7", "abc", "", "1.5", "nan", "1e7", "4000000", "10000000", "9" * 400,
              "2147483648"]  # fmt: skip
FLOAT_VALUES = ["0", "-1", "nan", "inf", "-inf", "1e308", "-1e308", "1e-300", "abc", "", "1e400", "1e9", "1e6",
                "0.5"]  # fmt: skip
CHOICE_JUNK = ["bogus", "", "a\nb", "\x1b[31mred", "AUTO", " auto"]

IN_PATHS = ["{tmp}/missing.yaml", "{tmp}/adir", "{tmp}/unreadable.yaml", "{tmp}/empty.yaml", "{tmp}/garbage.bin",
            "{tmp}/new\nline.yaml", "", "/dev/null", "x" * 5000, "{tmp}/existing.txt", "{tmp}/w.csv",
            "{tmp}/ro/missing.yaml"]  # fmt: skip
OUT_DIRS = ["{tmp}/ro", "{tmp}/ro/sub", "{tmp}/existing.txt", "{tmp}/missing/a/b", "{tmp}/new\nline", "",
            "/dev/null", "{tmp}/existing.txt/sub", "{tmp}/" + "d" * 300]  # fmt: skip
OUT_FILES = ["{tmp}/ro/f.png", "{tmp}/adir", "{tmp}/missing/a/f.png", "{tmp}/f.txt", "{tmp}/f",
             "{tmp}/existing.txt/f.png",
             "", "{tmp}/new\nline.png", "{tmp}/ro", "{tmp}/" + "f" * 300 + ".png"]  # fmt: skip


@dataclass(frozen=True)
class Opt:
    name: str  # "--samples", or "<design>" for a positional argument
    kind: str  # int | float | choice | flag | in | out-dir | out-file | wrench | positional-design | positional-task
    choices: tuple[str, ...] = ()
    heavy: bool = False  # valid values make the case slow


@dataclass(frozen=True)
class Command:
    name: str
    base: tuple[str, ...]
    opts: tuple[Opt, ...]
    weight: int
    extra: tuple[str, ...] = field(default=())


SOLVERS = ("auto", "socp", "barrier", "dual", "closed-form")

COMMANDS: tuple[Command, ...] = (
    Command(
        "check-design",
        ("check-design", "s2q-prototype"),
        (
            Opt("<design>", "positional-design"),
            Opt("--json", "flag"),
            Opt("--require", "choice", ("full-actuation", "hover")),
            Opt("--uncertainty", "in"),
            Opt("--faults", "int"),
        ),
        weight=3,
    ),  # fmt: skip
    Command(
        "feasible-set compute",
        ("feasible-set", "compute", "s3q-prototype", "--directions", "16", "--refine", "0"),
        (
            Opt("<design>", "positional-design"),
            Opt("--directions", "int"),
            Opt("--refine", "int"),
            Opt("--slice", "choice", ("none", "hover")),
            Opt("--method", "choice", ("closed-form", "socp")),
            Opt("--json", "flag"),
            Opt("--out", "out-dir"),
            Opt("--format", "choice", ("stl", "ply", "obj", "glb")),
            Opt("--tables", "choice", ("csv", "json")),
        ),
        weight=5,
    ),  # fmt: skip
    Command(
        "feasible-set plot",
        (
            "feasible-set",
            "plot",
            "s3q-prototype",
            "--out",
            "{tmp}/outdir/fig.png",
            "--directions",
            "16",
            "--refine",
            "0",
            "--dpi",
            "20",
        ),
        (
            Opt("<design>", "positional-design"),
            Opt("--out", "out-file"),
            Opt("--directions", "int"),
            Opt("--refine", "int"),
            Opt("--slice", "choice", ("none", "hover")),
            Opt("--method", "choice", ("closed-form", "socp")),
            Opt("--wrenches", "in"),
            Opt("--dpi", "int"),
            Opt("--format", "choice", ("png", "pdf", "svg")),
        ),
        weight=4,
    ),  # fmt: skip
    Command(
        "allocate",
        ("allocate", "s3q-prototype", "--hover"),
        (
            Opt("<design>", "positional-design"),
            Opt("--wrench", "wrench"),
            Opt("--hover", "flag"),
            Opt("--solver", "choice", SOLVERS),
            Opt("--json", "flag"),
        ),
        weight=8,
    ),  # fmt: skip
    Command(
        "certify-trajectory",
        ("certify-trajectory", "s3q-prototype", "s3q-rectangle"),
        (
            Opt("<design>", "positional-design"),
            Opt("<task>", "positional-task"),
            Opt("--samples", "int"),
            Opt("--rate", "float"),
            Opt("--json", "flag"),
            Opt("--out", "out-dir"),
            Opt("--time-scale", "flag", heavy=True),
            Opt("--solver", "choice", SOLVERS),
            Opt("--time-optimal", "flag", heavy=True),
            Opt("--grid", "int"),
            Opt("--safety", "float"),
            Opt("--max-speed", "float"),
            Opt("--max-accel", "float"),
            Opt("--dpi", "int"),
            Opt("--require", "choice", ("infeasible_samples<=0", "worst_sample.value<=1")),
            Opt("--uncertainty", "in"),
        ),
        weight=10,
    ),  # fmt: skip
    Command(
        "simulate",
        (
            "simulate",
            "s3q-prototype",
            "{tmp}/short-hover.yaml",
            "--duration",
            "0.1",
            "--no-sets",
            "--out",
            "{tmp}/outdir",
        ),
        (
            Opt("<design>", "positional-design"),
            Opt("<task>", "positional-task"),
            Opt("--scenario", "in"),
            Opt("--gains", "in"),
            Opt("--plant", "choice", ("rigid", "quadrotors")),
            Opt("--out", "out-dir"),
            Opt("--duration", "float"),
            Opt("--solver", "choice", SOLVERS),
            Opt("--json", "flag"),
            Opt("--no-sets", "flag"),
            Opt("--dpi", "int"),
            Opt("--require", "choice", ("position_rms_m<=1", "infeasible_steps<=0")),
        ),
        weight=5,
    ),  # fmt: skip
    Command(
        "run",
        ("run", "s3q-prototype", "{tmp}/short-hover.yaml", "--out", "{tmp}/outdir"),
        (
            Opt("<design>", "positional-design"),
            Opt("<task>", "positional-task"),
            Opt("--scenario", "in"),
            Opt("--plant", "choice", ("rigid", "quadrotors")),
            Opt("--out", "out-dir"),
            Opt("--rate", "float"),
            Opt("--gains", "in"),
            Opt("--duration", "float"),
            Opt("--solver", "choice", SOLVERS),
            Opt("--json", "flag"),
            Opt("--dpi", "int"),
            Opt("--require", "choice", ("simulation.position_rms_m<=1", "check_design.max_payload_kg>=0.5")),
        ),
        weight=1,
    ),  # fmt: skip
    Command(
        "compare",
        ("compare", "s3q-prototype", "s2q-prototype", "--directions", "16"),
        (
            Opt("<designs>", "positional-design"),
            Opt("--task", "in"),
            Opt("--json", "flag"),
            Opt("--out", "out-dir"),
            Opt("--directions", "int"),
            Opt("--grid", "int"),
            Opt("--dpi", "int"),
            Opt("--uncertainty", "in"),
            Opt("--faults", "int"),
        ),
        weight=1,
    ),  # fmt: skip
    Command(
        "export mjcf",
        ("export", "mjcf", "s3q-prototype", "--out", "{tmp}/outdir/m.xml"),
        (
            Opt("<design>", "positional-design"),
            Opt("--out", "out-file"),
            Opt("--joint-offset", "float"),
            Opt("--joint-friction", "float"),
            Opt("--thrust-lag", "float"),
            Opt("--solref-stop", "float"),
            Opt("--cone-sides", "int"),
            Opt("--cone-fit", "choice", ("inscribed", "circumscribed")),
            Opt("--timestep", "float"),
            Opt("--fixed-frame", "flag"),
        ),
        weight=2,
    ),  # fmt: skip
    Command(
        "design sweep",
        ("design", "sweep", "{tmp}/sweep.yaml", "--out", "{tmp}/outdir", "--workers", "0"),
        (
            Opt("<sweep_file>", "positional-design"),
            Opt("--out", "out-dir"),
            Opt("--workers", "workers"),
            Opt("--scheduler", "choice", ()),
            Opt("--budget", "int"),
            Opt("--dpi", "int"),
        ),
        weight=1,
    ),  # fmt: skip
    Command(
        "design optimize",
        ("design", "optimize", "{tmp}/optimize.yaml", "--out", "{tmp}/outdir", "--workers", "0", "--budget", "2"),
        (
            Opt("<sweep_file>", "positional-design"),
            Opt("--out", "out-dir"),
            Opt("--workers", "workers"),
            Opt("--scheduler", "choice", ()),
            Opt("--budget", "int"),
            Opt("--dpi", "int"),
        ),
        weight=1,
    ),  # fmt: skip
)

# never a large worker count: the machine is shared (a fork bomb is not a finding worth causing)
WORKER_VALUES = ["-1", "abc", "", "1.5", "nan", "0"]

_TIME_OPT_CHILDREN = {"--grid", "--safety", "--max-speed", "--max-accel"}


def fixture_files() -> tuple[dict[str, Any], dict[str, int], dict[str, int]]:
    """(files, dirs, chmod) present in every option case."""
    files = {
        "short-hover.yaml": text_spec(SHORT_HOVER),
        "gains.yaml": text_spec(GAINS_TEXT),
        "w.csv": text_spec(WRENCH_CSV),
        "existing.txt": text_spec("hello\n"),
        "empty.yaml": text_spec(""),
        "garbage.bin": {"b64": "AAEC/f7/iVBORw0KGgo="},
        "unreadable.yaml": text_spec(text_of(DESIGNS / "s3q-prototype.yaml")),
        "sweep.yaml": text_spec(SWEEP),
        "optimize.yaml": text_spec(OPTIMIZE),
    }
    dirs = {"ro": 0o755, "adir": 0o755}
    chmod = {"ro": 0o555, "unreadable.yaml": 0o000}
    return files, dirs, chmod


def _positional_index(base: list[str], which: str) -> int:
    start = 2 if base[0] in ("feasible-set", "export", "design") else 1
    return start + (0 if which in ("<design>", "<designs>", "<sweep_file>") else 1)


def _set_option(argv: list[str], name: str, values: list[str]) -> list[str]:
    """Replace ``name``'s value(s) in argv (or append it)."""
    out, i = [], 0
    while i < len(argv):
        if argv[i] == name:
            i += 1 + len(values)
            continue
        out.append(argv[i])
        i += 1
    return out + [name, *values]


def _value(rnd: random.Random, opt: Opt) -> tuple[list[str] | None, str]:
    """(argv values, label); None values = flag given twice / removed."""
    k = opt.kind
    if k == "int":
        v = rnd.choice(INT_VALUES)
        return [v], _short(v)
    if k == "float":
        v = rnd.choice(FLOAT_VALUES)
        return [v], v
    if k == "choice":
        v = rnd.choice(list(opt.choices) + CHOICE_JUNK)
        return [v], repr(v)
    if k == "workers":
        v = rnd.choice(WORKER_VALUES)
        return [v], repr(v)
    if k == "flag":
        return None, "flag"
    if k == "in":
        v = rnd.choice(IN_PATHS + ["s3q-hover-lab", "s3q-prototype"])
        return [v], repr(_short(v))
    if k == "out-dir":
        v = rnd.choice(OUT_DIRS)
        return [v], repr(_short(v))
    if k == "out-file":
        v = rnd.choice(OUT_FILES)
        return [v], repr(_short(v))
    if k == "wrench":
        vals = ["0", "0", "-22.66", "0", "0", "0"]
        mode = rnd.choice(["one", "one", "five", "seven", "all huge"])
        if mode == "one":
            i = rnd.randint(0, 5)
            vals[i] = rnd.choice(FLOAT_VALUES + ["1" + "0" * 400])
        elif mode == "five":
            vals = vals[:5]
        elif mode == "seven":
            vals = vals + ["0"]
        else:
            vals = ["1e300"] * 6
        return vals, " ".join(_short(v) for v in vals)
    if k == "positional-design":
        v = rnd.choice(IN_PATHS + ["s3q-hover", "no-such-design", "../designs/s3q-prototype"])
        return [v], repr(_short(v))
    v = rnd.choice(IN_PATHS + ["s3q-prototype", "s3q-hover-lab", "no-such-task"])
    return [v], repr(_short(v))


def _short(v: str) -> str:
    return v if len(v) <= 40 else f"{v[:12]}...({len(v)} chars)"


def _expect(opt: Opt, values: list[str] | None) -> list[str]:
    names = [opt.name.strip("<>")] if opt.name.startswith("<") else [opt.name]
    if not opt.name.startswith("<"):
        names.append(opt.name.lstrip("-"))  # "unknown solver 'x'", "shorten the duration" name the option too
    for v in values or []:
        if v.startswith("{tmp}/"):
            names.append(v.rsplit("/", 1)[-1][:60].replace("\n", "\\n"))  # a newline shown escaped
        elif v and not v.startswith("{"):
            names.append(v[:60].encode("unicode_escape").decode())  # control characters shown escaped
    return names


def option_case(rnd: random.Random, command: Command) -> dict[str, Any]:
    """One invocation of ``command`` with one or two hostile option values (or an unknown option...)."""
    argv = list(command.base)
    files, dirs, chmod = fixture_files()
    labels, names = [], []
    newline = False
    special = rnd.randint(0, 9)
    if special == 0:
        kind = rnd.choice(["unknown option", "extra argument", "missing argument", "option without value"])
        if kind == "unknown option":
            argv.append("--bogus-option")
            names.append("--bogus-option")
        elif kind == "extra argument":
            two = any(o.name == "<task>" for o in command.opts)
            argv.insert(_positional_index(argv, "<task>" if two else "<design>") + 1, "extra-arg")
            names.extend(["extra-arg", "extra argument"])
        elif kind == "missing argument":
            argv = argv[: _positional_index(argv, "<design>")]
        else:
            opts = [o for o in command.opts if o.kind not in ("flag", "positional-design", "positional-task")]
            o = rnd.choice(opts)
            argv = [a for a in argv if a != o.name] + [o.name]
            names.append(o.name)
        labels.append(kind)
    else:
        n = rnd.randint(1, 2)
        chosen = rnd.sample(list(command.opts), n)
        light = [o for o in command.opts if not o.heavy and o not in chosen]
        chosen = [rnd.choice(light) if o.heavy and rnd.random() < 0.6 else o for o in chosen]  # heavy = slow
        chosen = list({o.name: o for o in chosen}.values())
        for o in chosen:
            values, label = _value(rnd, o)
            newline = newline or any("\n" in v for v in values or [])
            if o.kind.startswith("positional"):
                argv[_positional_index(argv, o.name)] = values[0]  # type: ignore[index]
            elif o.kind == "flag":
                argv = argv + [o.name] * rnd.randint(1, 2)
                if o.name == "--time-optimal":
                    argv = _set_option(argv, "--grid", ["20"]) if "--grid" not in argv else argv
            else:
                argv = _set_option(argv, o.name, values or [])
                has_topt = any(x.name == "--time-optimal" for x in command.opts)
                if o.name in _TIME_OPT_CHILDREN and has_topt and "--time-optimal" not in argv:
                    if rnd.random() < 0.5:
                        argv.append("--time-optimal")
                        if "--grid" not in argv:
                            argv = _set_option(argv, "--grid", ["20"])
            labels.append(f"{o.name} {label}")
            names.extend(_expect(o, values))
    names.extend(a for a in argv if a.startswith("--"))  # an error about an interacting option names that one
    case = {
        "family": "options", "command": command.name, "description": "; ".join(labels), "argv": argv,
        "files": files, "dirs": dirs, "chmod": chmod, "expect_names": names, "expect_fields": [],
        "newline_input": newline,
    }  # fmt: skip
    return finish(case)
