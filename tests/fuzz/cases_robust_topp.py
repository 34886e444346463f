"""Fuzz cases of ``certify-trajectory --uncertainty FILE --time-optimal`` (issue 19, item 4).

One family through ``certify-trajectory s3q-prototype s3q-rectangle --uncertainty F --time-optimal
--grid 8``: the generic mutations of :mod:`tests.fuzz.mutate` on :data:`UNCERTAINTY`, a set with a
payload box, a mass scale, thrust and joint-range degradation and a disturbance box (which the
rectangle, a level task, retimes exactly). A bad file must exit 2 with one line naming it and the
field; a valid one gives a verdict (a robust retiming, or "no robust retiming" when some vertex cannot
fly the path) with no NaN in the JSON.
"""

from __future__ import annotations

import random
from typing import Any

import yaml

from tests.fuzz.cases import finish, text_spec
from tests.fuzz.mutate import b64, raw_mutation, render, tree_mutation

#: A valid uncertainty file whose robust retiming of s3q-rectangle exists (18 x 4 vertices).
UNCERTAINTY = """\
name: fuzz-robust-topp
payload: {mass_kg: [0, 0.3], com_m: {min: [-0.03, -0.03, 0.0], max: [0.03, 0.03, 0.05]}}
mass_scale: [0.95, 1.05]
inertia_scale: [0.9, 1.1]
thrust_scale: [0.9, 1.0]
joint_range_deg_delta: [-2, 0]
disturbance: {force_N: [0.5, 0.5, 0.0], torque_Nm: [0.0, 0.0, 0.0], frame: world}
"""


def robust_topp_case(rnd: random.Random) -> dict[str, Any]:
    """A mutated :data:`UNCERTAINTY` through ``certify-trajectory --uncertainty --time-optimal --grid 8``."""
    if rnd.randint(0, 9) < 8:
        m = tree_mutation(rnd, yaml.safe_load(UNCERTAINTY))
        spec, label, fields, nl = text_spec(render(m)), m.label, m.fields, m.newline
    else:
        data, label = raw_mutation(rnd, UNCERTAINTY)
        spec, fields, nl = b64(data), [], False
    argv = ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--uncertainty", "{tmp}/u.yaml",
            "--time-optimal", "--grid", "8", "--out", "{tmp}/out", "--json"]  # fmt: skip
    return finish({
        "family": "robust-topp", "command": "certify-trajectory", "description": f"u.yaml: {label}", "argv": argv,
        "files": {"u.yaml": spec}, "expect_names": ["u.yaml"], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip
