"""The campaign's own option checks and what an interruption leaves (smqtool.campaign.setup, .resume)."""

from __future__ import annotations

from pathlib import Path

import pytest

from smqtool.campaign.resume import DERIVED, discard_derived, interrupted
from smqtool.campaign.setup import build_campaign, check_arguments
from smqtool.errors import ArgumentError
from smqtool.report.campaign import interrupted_message


@pytest.mark.parametrize(
    ("kw", "option", "text"),
    [
        ({"runs": 0}, "--runs", "must be in [1, 1,000,000], got 0"),
        ({"runs": 1_000_001}, "--runs", "got 1000001"),
        ({"plant": "wind"}, "--plant", "unknown plant 'wind' (one of: rigid, quadrotors, mujoco)"),
        ({"solver": "magic"}, "--solver", "unknown solver 'magic' (one of: auto, socp, barrier, dual, closed-form)"),
        ({"duration": 0.0}, "--duration", "must be in (0, "),
        ({"duration": float("nan")}, "--duration", "got nan"),
    ],
)
def test_build_campaign_refuses_impossible_options_before_reading_any_file(
    kw: dict[str, object], option: str, text: str
) -> None:
    args = {"runs": 2, "plant": "rigid", "solver": "auto", "duration": None} | kw
    with pytest.raises(ArgumentError) as exc:  # the design does not exist: the option is refused first
        build_campaign("no-such-design", "no-such-task", **args)  # type: ignore[arg-type]
    assert exc.value.name == option and text in str(exc.value)
    with pytest.raises(ArgumentError):
        check_arguments(**args)  # type: ignore[arg-type]


def test_check_arguments_accepts_every_plant_and_solver() -> None:
    for plant in ("rigid", "quadrotors", "mujoco"):
        for solver in ("auto", "socp", "barrier", "dual", "closed-form"):
            check_arguments(1, plant, solver, 1.0)


def _folder(tmp_path: Path, rows: list[str]) -> Path:
    out = tmp_path / "c"
    (out / "worst").mkdir(parents=True)
    (out / "worst" / "run-3.yaml").write_text("name: x\n", encoding="utf-8")
    (out / "summary.json").write_text("{}\n", encoding="utf-8")
    (out / "report.html").write_text("<html></html>\n", encoding="utf-8")
    (out / "results.csv").write_text("run,seed,key\n" + "".join(r + "\n" for r in rows), encoding="utf-8")
    return out


def test_interrupted_counts_this_campaigns_rows_and_removes_the_derived_outputs(tmp_path: Path) -> None:
    out = _folder(tmp_path, ["0,10,k", "2,12,k", "2,12,k", "7,17,k"])  # run 2 twice, run 7 beyond 5 runs
    state = interrupted(out, 5)
    assert (state.kept, state.total, state.table) == (2, 5, out / "results.csv")
    assert state.removed == ("summary.json", "report.html", "worst/")
    assert sorted(p.name for p in out.iterdir()) == ["results.csv"]
    assert interrupted_message(state) == (
        f"interrupted: 2 of 5 rows are kept in {out / 'results.csv'} (summary.json, report.html, worst/ removed: "
        "they are written once every row is done); rerun the same command to resume"
    )


def test_interrupted_messages_without_rows_and_with_every_row(tmp_path: Path) -> None:
    empty = interrupted(tmp_path / "none", 3)  # no folder at all
    assert (empty.kept, empty.removed) == (0, ())
    assert interrupted_message(empty) == "interrupted before any run finished: nothing was written"
    out = _folder(tmp_path, ["0,1,k", "1,2,k"])
    done = interrupted(out, 2)
    assert interrupted_message(done).startswith(
        f"interrupted while writing the outputs: all 2 rows are kept in {out / 'results.csv'} (summary.json, "
    )
    assert interrupted_message(done).endswith("to write summary.json and report.html (nothing is simulated again)")


def test_an_unreadable_table_keeps_nothing_and_other_files_in_worst_stay(tmp_path: Path) -> None:
    out = _folder(tmp_path, [])
    (out / "results.csv").write_bytes(b"\xff\xfe not a table")
    (out / "worst" / "notes.txt").write_text("mine\n", encoding="utf-8")
    assert interrupted(out, 4).kept == 0
    assert (out / "worst" / "notes.txt").exists() and not (out / "worst" / "run-3.yaml").exists()
    assert discard_derived(out) == ["worst/"] and set(DERIVED) == {"summary.json", "report.html", "worst"}
