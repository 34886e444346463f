"""Strict sweep-file reading: every bad entry names the file and the field."""

import dataclasses
import textwrap

import pytest

from smqtool.errors import BudgetError, DesignError
from smqtool.io.sweep_file import load_sweep
from smqtool.studio.sampling import candidate_count, candidate_params
from smqtool.studio.spec import SweepSpec, read_spec
from smqtool.studio.sweep_file import (
    ABSENT,
    REQUIRED,
    SECTIONS,
    OptimizerOptions,
    Parameter,
    TaskOptions,
    read_sections,
)

GOOD = """\
name: t
base: s3q-prototype
parameters:
  polygon.n: {values: [3, 4]}
  polygon.circumradius_m: {range: {start: 0.4, stop: 0.8, step: 0.2}}
constraints:
  - max_payload_kg >= 1.5
  - tasks.s3q-rectangle.certified
objectives:
  - minimize: mass_kg
"""

# (replace this, by this, field named in the message)
BAD = [
    ("name: t\n", "name: t\ncolour: red\n", "colour: unknown key"),
    ("{values: [3, 4]}", "{values: [3, 40]}", "parameters.polygon.n.values[1]: must be <= 12"),
    ("{values: [3, 4]}", "{values: [3, 3.5]}", "parameters.polygon.n.values[1]: must be an integer"),
    ("{values: [3, 4]}", "{values: [3, .inf]}", "parameters.polygon.n.values[1]: must be finite"),
    ("step: 0.2", "step: 0", "parameters.polygon.circumradius_m.range.step: must be > 0"),
    ("step: 0.2", "stepp: 0.2", "parameters.polygon.circumradius_m.range.stepp: unknown key"),
    ("polygon.n: {values", "polygon.m: {values", "parameters.polygon.m: unknown parameter"),
    (
        "polygon.n: {values",
        "design.frame.masss: {values",
        "parameters.design.frame.masss: 'frame.masss' is not a number",
    ),
    ("max_payload_kg >= 1.5", "max_paylod_kg >= 1.5", "constraints[0]: unknown metric 'max_paylod_kg'"),
    ("max_payload_kg >= 1.5", "max_payload_kg => 1.5", "constraints[0]: cannot read constraint"),
    ("tasks.s3q-rectangle.certified", "tasks.nope.certified", "constraints[1]: unknown task 'nope'"),
    ("tasks.s3q-rectangle.certified", "tasks.s3q-rectangle.speed", "constraints[1]: unknown metric"),
    ("minimize: mass_kg", "minimise: mass_kg", "objectives[0].minimise: unknown key"),
    ("minimize: mass_kg", "minimize: weight", "objectives[0].minimize: unknown metric 'weight'"),
    ("base: s3q-prototype", "base: no-such-design", "base: no such design file"),
    (
        "  polygon.circumradius_m: {range: {start: 0.4, stop: 0.8, step: 0.2}}\n",
        "",
        "parameters.polygon.n: a polygon layout needs polygon.n and exactly one of",
    ),
]


def _write(tmp_path, text):
    p = tmp_path / "sweep.yaml"
    p.write_text(text)
    return p


def test_good_file_reads(tmp_path):
    spec = read_spec(_write(tmp_path, GOOD))
    assert spec.parameter_names() == ["polygon.n", "polygon.circumradius_m"]
    assert spec.parameters[1].values == pytest.approx((0.4, 0.6, 0.8))
    assert "tasks.s3q-rectangle.certified" in spec.metrics and "s3q-rectangle" in spec.tasks
    assert candidate_count(spec) == 6
    grid = candidate_params(spec, 100)
    assert [(g["polygon.n"], round(g["polygon.circumradius_m"], 9)) for g in grid] == [
        (3, 0.4),
        (3, 0.6),
        (3, 0.8),
        (4, 0.4),
        (4, 0.6),
        (4, 0.8),
    ]


@pytest.mark.parametrize(("old", "new", "message"), BAD)
def test_bad_entries_name_file_and_field(tmp_path, old, new, message):
    assert old in GOOD
    p = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(DesignError) as e:
        read_spec(p)
    assert str(e.value).startswith(f"{p}: ")
    assert message in str(e.value)


def test_budget_and_sampling(tmp_path):
    text = (
        GOOD
        + textwrap.dedent("""\
        budget: 10
        sampling: {method: sobol, samples: 8, seed: 3}
        """)
    ).replace("polygon.n: {values: [3, 4]}", "polygon.n: {bounds: [3, 6]}")
    spec = read_spec(_write(tmp_path, text))
    with pytest.raises(BudgetError, match="24 candidates, more than the budget of 10"):
        candidate_params(spec, 10)
    a = candidate_params(spec, 100)
    assert a == candidate_params(spec, 100)  # seeded
    assert len(a) == 24 and {g["polygon.n"] for g in a} <= {3.0, 4.0, 5.0, 6.0}
    assert len({g["polygon.n"] for g in a}) >= 3
    no_sampling = text.replace("sampling: {method: sobol, samples: 8, seed: 3}\n", "")
    with pytest.raises(DesignError, match="parameters.polygon.n: bounds need a sampling"):
        candidate_params(read_spec(_write(tmp_path, no_sampling)), 100)


def test_random_sampling_stays_in_bounds(tmp_path):
    text = GOOD.replace("{range: {start: 0.4, stop: 0.8, step: 0.2}}", "{bounds: [0.4, 0.8]}")
    text += "sampling: {method: random, samples: 50, seed: 1}\n"
    g = candidate_params(read_spec(_write(tmp_path, text)), 1000)
    r = [x["polygon.circumradius_m"] for x in g]
    assert len(g) == 100 and min(r) >= 0.4 and max(r) <= 0.8 and len(set(r)) == 50


# (appended to GOOD, message): one per key BAD does not reach; the messages are those of the reader before
# it built the typed spec directly (checked against it on 101 variants, issue 23)
APPENDED = [
    ("budget: 2.5\n", "budget: must be an integer, got 2.5"),
    ("require: [fly]\n", "require[0]: unknown requirement 'fly' (one of: full-actuation, hover)"),
    ("frame_model: {hub_mass_kg: 0, arm_mass_kg_per_m: 0}\n", "frame_model: hub_mass_kg and arm_mass_kg_per_m cannot"),
    (
        "frame_model: {hub_mass_kg: 0.2, arm_mass_kg_per_m: 0.3, hub_inertia_kgm2: [1, 0, 3]}\n",
        "frame_model.hub_inertia_kgm2[1]: must be in (0, 1e4], got 0",
    ),
    ("sampling: {method: grid, samples: 8}\n", "sampling.method: must be one of random, sobol, got 'grid'"),
    ("tasks: {'bad name': x.yaml}\n", "tasks.bad name: task names may use letters, digits, '-' and '_' only"),
    ("uncertainty: nope\n", "uncertainty: no such uncertainty file file or bundled uncertainty file"),
    ("task_options: {grid: 2.5}\n", "task_options.grid: must be an integer, got 2.5"),
    ("task_options: {safety: 1}\n", "task_options.safety: must be < 1, got 1"),
    ("optimizer: {tol: true}\n", "optimizer.tol: must be a number, got a boolean (True)"),
    ("optimizer: {popsize: 1001}\n", "optimizer.popsize: must be <= 1000, got 1001"),
    ("best: x\n", "best: must be a number, got the string 'x'"),
]


@pytest.mark.parametrize(("extra", "message"), APPENDED)
def test_every_key_names_file_and_field(tmp_path, extra, message):
    p = _write(tmp_path, GOOD + extra)
    with pytest.raises(DesignError) as e:
        read_spec(p)
    assert str(e.value).startswith(f"{p}: ") and message in str(e.value)


def test_the_spec_is_typed_throughout(tmp_path):
    text = GOOD + "optimizer: {seed: 3, maxiter: 5}\ntask_options: {grid: 20}\n"
    spec = read_spec(_write(tmp_path, text))
    assert spec.optimizer == OptimizerOptions(seed=3, maxiter=5, popsize=8, tol=0.01)
    assert spec.task_options == TaskOptions(rate_hz=100.0, grid=20, safety=0.1)
    assert all(isinstance(p, Parameter) for p in spec.parameters)
    assert not hasattr(spec, "extra")  # SweepSpec.extra was never used (issue 23)


def test_every_top_level_key_is_one_section_and_one_spec_field(tmp_path):
    fields = {f.name for f in dataclasses.fields(SweepSpec)}
    keys = [k for k, _, _ in SECTIONS]
    assert len(keys) == len(set(keys)) and set(keys) | {"source", "base_doc"} == fields
    assert [k for k, _, d in SECTIONS if d is REQUIRED] == ["name", "base", "parameters"]
    c = read_sections(load_sweep(_write(tmp_path, GOOD)), "g.yaml", tmp_path)  # typed values from the mapping
    assert set(c.got) == set(keys)
    assert {k for k, _, d in SECTIONS if d is ABSENT} == {k for k, v in c.got.items() if v is None}
    assert all(isinstance(p, Parameter) for p in c.got["parameters"])
