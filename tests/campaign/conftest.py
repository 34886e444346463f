"""Small campaigns shared by the campaign tests: s3q-prototype hovering for 1 s (a few ms per run)."""

from __future__ import annotations

from pathlib import Path

import pytest

UNCERTAINTY = """\
name: campaign-test
description: payload, mass, thrust, a static wrench, gusts and one dead quadrotor
payload: {mass_kg: [0, 0.2], com_m: {min: [-0.02, -0.02, 0.0], max: [0.02, 0.02, 0.04]}}
mass_scale: [0.95, 1.05]
thrust_scale: [0.9, 1.0]
disturbance: {force_N: [0.5, 0.5, 0.2], torque_Nm: [0.05, 0.05, 0.05], frame: world}
faults: {count: 1}
campaign:
  fault: {window_s: [0.2, 0.8], mode: weak, thrust_scale: 0.9, detected_after_s: 0.05}
  gusts: {force_std_N: [0.0, 0.4], torque_std_Nm: [0.0, 0.1]}
"""


@pytest.fixture(scope="module")
def uncertainty_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An uncertainty file drawing every kind of campaign parameter."""
    path = tmp_path_factory.mktemp("unc") / "campaign-test.yaml"
    path.write_text(UNCERTAINTY, encoding="utf-8")
    return path
