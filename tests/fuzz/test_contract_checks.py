"""The contract checker itself: it must flag each broken promise (else the fuzz suite could not fail)."""

from __future__ import annotations

from typing import Any

import yaml

from tests.fuzz.contract import check, strict_json
from tests.fuzz.driver import innermost_product_frame, parse_faulthandler_dump
from tests.fuzz.mutate import DupMap, Raw, emit_yaml

CASE = {"family": "design", "command": "allocate", "argv": ["allocate", "{tmp}/d.yaml", "--json"],
        "expect_names": ["d.yaml"], "expect_fields": ["mass"]}  # fmt: skip
EMPTY = {"files": {}, "dirs": []}


def _res(**kw: Any) -> dict[str, Any]:
    r = {"exit_code": 2, "stdout": "", "stderr": "error: d.yaml: frame.mass: must be > 0\n", "exception": None,
         "warnings": [], "wall_s": 0.1, "cpu_s": 0.1, "before": EMPTY, "after": EMPTY, "json_files": {}}  # fmt: skip
    r.update(kw)
    return r


def _symptoms(res: dict[str, Any], case: dict[str, Any] = CASE) -> set[str]:
    return {v.symptom for v in check(case, res)}


def test_a_clean_refusal_passes() -> None:
    assert check(CASE, _res()) == []


def test_each_broken_promise_is_flagged() -> None:
    assert "uncaught exception" in _symptoms(
        _res(
            exit_code=1,
            stderr="",
            exception={
                "type": "OverflowError",
                "message": "x",
                "frames": [["/r/smqtool/io/schema.py", "number", 3]],
            },
        )  # fmt: skip
    )
    assert "traceback printed" in _symptoms(_res(stderr="Traceback (most recent call last):\n  x\nValueError\n"))
    assert "exit 2 without one error line" in _symptoms(_res(stderr="Usage: smqtool x\nTry --help\n\nError: bad\n"))
    assert "error line does not start with 'error:'" in _symptoms(_res(stderr="d.yaml: frame.mass: bad\n"))
    assert "error line does not name the file/option" in _symptoms(_res(stderr="error: frame.mass: bad\n"))
    assert "error line does not name the field" in _symptoms(_res(stderr="error: d.yaml: bad\n"))
    warn = {"category": "RuntimeWarning", "message": "overflow", "filename": "f", "lineno": 1, "stack": []}
    assert "RuntimeWarning issued" in _symptoms(_res(warnings=[warn]))
    assert "exit code outside {0,1,2,3}" in _symptoms(_res(exit_code=4, stderr=""))
    assert "NaN/Infinity in JSON" in _symptoms(_res(exit_code=0, stderr="", stdout='{"a": [1, NaN]}'))
    assert "NaN/Infinity in JSON" in _symptoms(_res(exit_code=0, stderr="", stdout="{}",
                                                    json_files={"out/metrics.json": '{"x": Infinity}'}))  # fmt: skip
    after = {"files": {"out/a.csv": [1, 1]}, "dirs": ["out"]}
    assert "files left after a failed run" in _symptoms(_res(after=after))
    assert "empty folder left after a failed run" in _symptoms(_res(after={"files": {}, "dirs": ["out"]}))
    part = {"files": {"out/.a.x.part.csv": [1, 1]}, "dirs": ["out"]}
    assert "temporary file left behind" in _symptoms(_res(exit_code=0, stderr="", stdout="{}", after=part))
    assert "time budget exceeded" in _symptoms({"aborted": "timeout", "wall_s": 21.0, "stack": []})
    slow = _res(cpu_s=5.0, stderr="error: d.yaml: frame.mass: 10**9 samples exceed the limit\n")
    assert "refusal took > 1 s CPU" in _symptoms(slow)
    assert "nan in printed output" in _symptoms(
        _res(exit_code=0, stderr="", stdout="rms nan cm\n"), dict(CASE, argv=["allocate", "x"])
    )


def test_strict_json_rejects_non_finite_constants() -> None:
    assert strict_json('{"a": 1.5}')[1] is None
    for bad in ("NaN", "Infinity", "-Infinity", '{"a": NaN}'):
        assert strict_json(bad)[1] is not None


def test_frames_and_dumps_are_located_in_the_product() -> None:
    frames = [["/x/click/core.py", "invoke", 1], ["/w/smqtool/io/schema.py", "number", 9],
              ["/usr/lib/python3.11/json/decoder.py", "decode", 2]]  # fmt: skip
    assert innermost_product_frame(frames) == "smqtool/io/schema.py:number"
    dump = ('Current thread 0x0001 (most recent call first):\n  File "/w/smqtool/trajectory/tasks/task.py", line 12 in '
            'sample\n  File "/x/click/core.py", line 3 in invoke\n')  # fmt: skip
    assert innermost_product_frame(parse_faulthandler_dump(dump)) == "smqtool/trajectory/tasks/task.py:sample"


def test_emitter_writes_what_the_mutation_says() -> None:
    doc = {"a": 1e308, "b": Raw("1" + "0" * 400), "c": float("nan"), "d": DupMap((("k", 1), ("k", 2))),
           "e": "x\ny", "f": [1e-300, -1e308, float("-inf")]}  # fmt: skip
    text = emit_yaml(doc)
    with_dups = yaml.safe_load(text)
    assert with_dups["a"] == 1e308 and with_dups["b"] == 10**400 and with_dups["c"] != with_dups["c"]
    assert '{"k": 1, "k": 2}' in text and with_dups["d"] == {"k": 2}
    assert with_dups["e"] == "x\ny" and with_dups["f"] == [1e-300, -1e308, float("-inf")]


def test_exit_3_is_flagged_only_where_the_case_forbids_it() -> None:
    undecided = _res(exit_code=3, stderr="error: check-design: could not decide: ray shooting did not close\n")
    assert "exit 3 on a well-formed edge design" not in _symptoms(undecided)
    edge = {**CASE, "family": "edge", "forbid_exit": [3]}
    assert "exit 3 on a well-formed edge design" in _symptoms(undecided, edge)
    assert check(edge, _res(exit_code=1, stderr="", stdout="{}")) == []


def test_the_cannot_hover_refusal_is_the_only_exit_1_without_json() -> None:
    sim = {**CASE, "command": "simulate", "argv": ["simulate", "{tmp}/d.yaml", "s3q-hover", "--json"]}
    line = "cannot hover at level attitude: d's hover wrench G (weight 22.66 N) is outside its feasible set\n"
    assert check(sim, _res(exit_code=1, stderr=line)) == []
    assert "stdout of --json is not JSON" in _symptoms(_res(exit_code=1, stderr="something else\n"), sim)
    assert "stdout of --json is not JSON" in _symptoms(_res(exit_code=1, stderr=line + "second line\n"), sim)
