"""One uncertainty file serves check-design, certify-trajectory and simulate --runs: its ``campaign`` section."""

from __future__ import annotations

import pytest

from smqtool.errors import DesignError
from smqtool.robust.uncertainty_file import load_uncertainty, parse_uncertainty


def test_the_bundled_campaign_file_loads_for_the_robust_figures() -> None:
    u = load_uncertainty("payload-1kg-one-dead")
    assert u.fault_count == 1 and u.payload_mass == (0.0, 1.0)


def test_a_campaign_section_that_is_not_a_mapping_names_the_field() -> None:
    with pytest.raises(DesignError, match="campaign: must be a mapping"):
        parse_uncertainty({"name": "x", "campaign": 3}, "u.yaml")
