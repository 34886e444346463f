"""Numbers a user reads: range values and generated design numbers are short decimals (issue 22)."""

import re
import textwrap

import numpy as np
import yaml

from smqtool.studio.family import candidate_doc, tidy
from smqtool.studio.spec import parse_sweep, read_spec

NOISE = re.compile(r"\d\.\d*(0{6,}\d|9{6,}\d)")  # 0.6000000000000001, 2.3699999999999997


def test_range_values_are_the_decimal_steps():
    doc = {
        "name": "r",
        "base": "s3q-prototype",
        "parameters": {
            "polygon.n": {"values": [3]},
            "polygon.side_m": {"range": {"start": 0.1, "stop": 1.0, "step": 0.1}},
        },
    }
    vals = parse_sweep(doc, "r.yaml").parameters[1].values
    assert vals == (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)  # not 0.30000000000000004, 0.6000000000000001


def test_tidy_changes_values_by_at_most_half_a_unit_of_the_15th_digit():
    x = np.array([0.6000000000000001, 2.3699999999999997, -0.19999999999999996, 1.0 / 3.0, 0.0, 1e-300])
    t = tidy(x)
    assert t.tolist()[:3] == [0.6, 2.37, -0.2]
    np.testing.assert_allclose(t, x, rtol=5e-15, atol=0)


def test_generated_design_numbers_are_short(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(
        textwrap.dedent("""\
            name: s
            base: s3q-prototype
            frame_model: {hub_mass_kg: 0.15, arm_mass_kg_per_m: 0.35}
            parameters:
              polygon.n: {values: [3, 5, 6]}
              polygon.circumradius_m: {range: {start: 0.1, stop: 0.7, step: 0.3}}
              tilt.outward_deg: {values: [10]}
            """)
    )
    spec = read_spec(f)
    from smqtool.io.design_writer import dump_design
    from smqtool.io.loader import load_design
    from smqtool.studio.sampling import candidate_params

    for k, params in enumerate(candidate_params(spec, 100)):
        doc = candidate_doc(spec.base_doc, params, spec.frame_model, f"s-c{k}")
        text = dump_design(doc)
        assert not NOISE.search(text), NOISE.search(text).group(0)
        p = tmp_path / f"c{k}.yaml"
        p.write_text(text)
        # the written file is exactly the evaluated document
        assert yaml.safe_load(text)["frame"] == doc["frame"]
        load_design(p)
