"""The curated API of ``smqtool``: lazy, cheap to import, and the same answers as the library below."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import smqtool

FUNCTIONS = [
    "load_design",
    "load_task",
    "assess",
    "feasible_sets",
    "allocate",
    "certify",
    "time_scale",
    "time_optimal",
    "simulate",
    "compare",
    "sweep",
]
TYPES = [
    "Design",
    "Task",
    "DesignAssessment",
    "FeasibleSets",
    "AllocationResult",
    "Certification",
    "TimeScaling",
    "ToppResult",
    "SimulationResult",
    "Comparison",
    "SweepOutcome",
]


def test_all_and_dir_list_the_surface() -> None:
    for name in FUNCTIONS + TYPES:
        assert name in smqtool.__all__ and name in dir(smqtool)
        assert getattr(smqtool, name) is not None
    with pytest.raises(AttributeError):
        smqtool.no_such_thing  # noqa: B018


def test_import_is_cheap_and_lazy() -> None:
    code = (
        "import time, sys; t = time.process_time(); import smqtool; dt = time.process_time() - t; "
        "heavy = [m for m in ('numpy', 'numba', 'scipy', 'cvxpy', 'matplotlib') if m in sys.modules]; "
        "print(dt, ','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert float(out[0]) < 0.3, f"import smqtool took {out[0]} s CPU"
    assert len(out) == 1, f"import smqtool imported {out[1]}"
    tt = subprocess.run([sys.executable, "-X", "importtime", "-c", "import smqtool"], capture_output=True, text=True)
    total_us = int(tt.stderr.strip().splitlines()[-1].split("|")[1])
    assert total_us < 300_000


def test_assess_as_in_the_issue() -> None:
    from smqtool.io import load_design
    from smqtool.wrenchset.assessment import assess_design

    a = smqtool.assess(smqtool.load_design("s3q-prototype"))
    ref = assess_design(load_design("s3q-prototype"))
    assert isinstance(a, smqtool.DesignAssessment)
    assert a.figures() == ref.figures()
    assert smqtool.assess("s3q-prototype").figures() == ref.figures()


def test_functions_match_the_library() -> None:
    from smqtool.trajectory.certify import certify

    d = smqtool.load_design("s3q-prototype")
    c = smqtool.certify(d, "s3q-hover")
    ref = certify(d.platform, smqtool.load_task("s3q-hover"), rate=100.0)  # the documented default
    assert isinstance(c, smqtool.Certification) and c.certified == ref.certified
    assert np.array_equal(c.t, ref.t)
    r = smqtool.allocate(d.platform, d.platform.G())
    assert isinstance(r, smqtool.AllocationResult) and r.feasible
    bad = smqtool.allocate(d, 100 * d.platform.G())
    assert not bad.feasible


def test_bad_input_raises_smq_errors() -> None:
    with pytest.raises(smqtool.DesignError):
        smqtool.load_design("no-such-design")
    with pytest.raises(smqtool.TaskError):
        smqtool.load_task("no-such-task")
    with pytest.raises(smqtool.SmqError):
        smqtool.time_optimal("s3q-prototype", "s3q-hover")
