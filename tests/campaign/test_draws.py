"""Draws: a function of the seed alone, inside the stated intervals, distinct failing quadrotors."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from smqtool.campaign.draws import draw_run, parameter_names
from smqtool.campaign.setup import build_campaign
from smqtool.io.locate import designs_dir

OCTAGON = designs_dir() / "s8q-octagon.yaml"

TWO_FAULTS = """\
name: two
payload: {mass_kg: [0.2, 0.2]}
faults: {count: 2}
campaign: {fault: {window_s: [1.0, 3.0], mode: stuck}}
"""


def test_draws_depend_on_the_seed_alone(uncertainty_file: Path) -> None:
    small = build_campaign("s3q-prototype", "s3q-hover", "s3q-hover-lab", runs=3, uncertainty=str(uncertainty_file),
                           duration=1.0)  # fmt: skip
    big = build_campaign("s3q-prototype", "s3q-hover", "s3q-hover-lab", runs=300, uncertainty=str(uncertainty_file),
                         duration=1.0)  # fmt: skip
    for k in range(3):
        assert draw_run(small, k).params == draw_run(big, k).params
    assert draw_run(big, 0).params != draw_run(big, 1).params


def test_two_faults_distinct_and_uniform_in_the_window(tmp_path: Path) -> None:
    path = tmp_path / "two.yaml"
    path.write_text(TWO_FAULTS, encoding="utf-8")
    spec = build_campaign(str(OCTAGON), "s3q-hover", None, runs=400, uncertainty=str(path), duration=4.0)
    payload = ["payload_kg", "payload_com_x_m", "payload_com_y_m", "payload_com_z_m"]
    faults = ["fault_quadrotor_1", "fault_at_s_1", "fault_quadrotor_2", "fault_at_s_2"]
    assert parameter_names(spec) == payload + faults
    quads, times = [], []
    for k in range(400):
        d = draw_run(spec, k)
        assert d.params["payload_kg"] == 0.2 and d.scenario.payload is not None
        a, b = d.scenario.faults
        assert a.quadrotor < b.quadrotor and a.mode.value == "stuck" and a.detected_after_s is None
        quads += [a.quadrotor, b.quadrotor]
        times += [a.at_s, b.at_s]
    counts = np.bincount(quads, minlength=8)
    assert counts.min() > 60 and counts.max() < 140  # 100 expected per quadrotor
    t = np.array(times)
    assert t.min() >= 1.0 and t.max() <= 3.0 and abs(t.mean() - 2.0) < 0.05
