"""Campaign rows: no randomness gives identical rows; the rows do not depend on the backend; a rerun resumes."""

from __future__ import annotations

import os
import socket
import warnings
from pathlib import Path

import pytest

from smqtool.campaign import run_campaign
from smqtool.campaign.setup import build_campaign
from smqtool.campaign.spec import CampaignSpec
from smqtool.io.sweep_table import read_table
from smqtool.parallel import open_backend

DESIGN, TASK = "s3q-prototype", "s3q-hover"


@pytest.fixture(scope="module")
def noisy(uncertainty_file: Path) -> CampaignSpec:
    """8 runs of 1 s with noise, gusts, draws of every kind and a weak quadrotor."""
    return build_campaign(DESIGN, TASK, "s3q-hover-lab", runs=8, uncertainty=str(uncertainty_file), duration=1.0)


@pytest.fixture(scope="module")
def serial_table(noisy: CampaignSpec, tmp_path_factory: pytest.TempPathFactory) -> str:
    out = tmp_path_factory.mktemp("serial")
    with open_backend(0) as b:
        run_campaign(noisy, out, b)
    return (out / "results.csv").read_text(encoding="utf-8")


def test_no_randomness_gives_identical_rows(tmp_path: Path) -> None:
    spec = build_campaign(DESIGN, TASK, None, runs=5, duration=1.0)  # ideal scenario, no uncertainty
    with open_backend(0) as b:
        res = run_campaign(spec, tmp_path, b)
    head, rows = read_table(tmp_path / "results.csv")
    assert [r[0] for r in rows] == ["0", "1", "2", "3", "4"] and [r[1] for r in rows] == ["0", "1", "2", "3", "4"]
    tails = {tuple(r[3:]) for r in rows}  # everything after run, seed and key
    assert len(tails) == 1
    assert res.summary.success_rate == 1.0 and res.summary.statuses == {"completed": 5}
    assert res.summary.metrics["position_max_m"].max == res.summary.metrics["position_max_m"].min


def test_draws_make_rows_differ_and_stay_in_range(serial_table: str, noisy: CampaignSpec) -> None:
    import csv
    import io

    rows = list(csv.DictReader(io.StringIO(serial_table)))
    assert len(rows) == 8
    assert len({r["position_max_m"] for r in rows}) == 8
    for r in rows:
        assert 0.0 <= float(r["payload_kg"]) <= 0.2
        assert 0.9 <= float(r["thrust_scale"]) <= 1.0
        assert 0.2 <= float(r["fault_at_s"]) <= 0.8
        assert r["fault_quadrotor"] in ("q1", "q2", "q3")
        assert abs(float(r["force_N_x"])) <= 0.5 and 0.0 <= float(r["gust_torque_std_Nm"]) <= 0.1


def test_local_cluster_of_two_gives_the_serial_table(noisy: CampaignSpec, serial_table: str, tmp_path: Path) -> None:
    """Also: no warning when port 8787 is taken (another cluster on the machine; it used to print a UserWarning),
    and the workers run without Dask's MALLOC_TRIM_THRESHOLD_."""
    taken = socket.socket()
    try:
        taken.bind(("127.0.0.1", 8787))
        taken.listen()
    except OSError:
        pass  # already taken by someone else: the same situation
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with open_backend(2) as b:
                run_campaign(noisy, tmp_path, b, chunk=1)
                trim = b.client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_")
    finally:
        taken.close()
    assert (tmp_path / "results.csv").read_text(encoding="utf-8") == serial_table
    assert not [w for w in caught if "already in use" in str(w.message)]
    # the workers keep glibc's adaptive trim threshold (Dask's 65536 cost a third more CPU per run)
    assert list(trim.values()) == [None, None]


def test_interrupted_campaign_resumes_to_the_same_table(noisy: CampaignSpec, serial_table: str, tmp_path: Path) -> None:
    calls = []

    def interrupt_after_two_chunks(done: int, total: int) -> None:
        calls.append(done)
        if len(calls) == 3:  # the start, then two chunks of 2 runs
            raise KeyboardInterrupt

    with open_backend(0) as b, pytest.raises(KeyboardInterrupt):
        run_campaign(noisy, tmp_path, b, progress=interrupt_after_two_chunks, chunk=2)
    path = tmp_path / "results.csv"
    assert len(read_table(path)[1]) == 4
    with path.open("a", encoding="utf-8") as f:
        f.write("5,6,torn row without its end")  # a row cut short by the interruption
    with open_backend(0) as b:
        res = run_campaign(noisy, tmp_path, b)
    assert (res.resumed, res.evaluated) == (4, 4)
    assert path.read_text(encoding="utf-8") == serial_table


def test_another_campaign_in_the_folder_is_refused(noisy: CampaignSpec, serial_table: str, tmp_path: Path) -> None:
    from smqtool.errors import ArgumentError

    (tmp_path / "results.csv").write_text(serial_table, encoding="utf-8")
    other = build_campaign(DESIGN, TASK, None, runs=2, duration=1.0)  # no drawn parameters: other columns
    with open_backend(0) as b, pytest.raises(ArgumentError, match="another campaign"):
        run_campaign(other, tmp_path, b)
