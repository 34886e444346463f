"""Fuzz cases of campaigns (``simulate ... --runs N``, issue 20): hostile options and mutated uncertainty files.

Reuses the option machinery of :mod:`tests.fuzz.options` (one Command entry for a campaign's options)
and the file mutations of :mod:`tests.fuzz.cases` on an uncertainty file with a ``campaign`` section.
Every case runs two runs of 0.1-1 s serially (``--workers 0`` unless the case sets the option to a
value that is refused before any worker starts).
"""

from __future__ import annotations

import random
from typing import Any

import yaml

from tests.fuzz.cases import finish, mutated_yaml, text_spec
from tests.fuzz.options import Command, Opt, option_case

#: An uncertainty file drawing every kind of campaign parameter (one dead quadrotor in the first second).
UNCERTAINTY = """\
name: fuzz-campaign
description: payload, mass, thrust, a static wrench, gusts and one dead quadrotor
payload: {mass_kg: [0, 0.5], com_m: {min: [-0.02, -0.02, 0.0], max: [0.02, 0.02, 0.04]}}
mass_scale: [0.95, 1.05]
thrust_scale: [0.9, 1.0]
disturbance: {force_N: [0.5, 0.5, 0.2], torque_Nm: [0.05, 0.05, 0.05], frame: world}
faults: {count: 1}
campaign:
  fault: {window_s: [0.2, 0.8], mode: dead, detected_after_s: 0.05}
  gusts: {force_std_N: [0.0, 0.4], torque_std_Nm: [0.0, 0.1]}
"""

CAMPAIGN = Command(
    "simulate",
    ("simulate", "s3q-prototype", "{tmp}/short-hover.yaml", "--runs", "2", "--workers", "0", "--duration", "0.1",
     "--out", "{tmp}/outdir", "--json"),  # fmt: skip
    (
        Opt("--runs", "int"),
        Opt("--workers", "workers"),
        Opt("--scheduler", "choice", ()),  # junk addresses only, like design sweep's
        Opt("--uncertainty", "in"),
        Opt("--success", "choice", ("position_max_m<=0.1", "infeasible_steps==0", "bogus_metric<=1")),
        Opt("--require", "choice", ("success_rate>=0.5", "metrics.position_max_m.p95<=1", "bogus<=1")),
        Opt("--scenario", "in"),
        Opt("--duration", "float"),
        Opt("--out", "out-dir"),
    ),
    weight=1,
)


def campaign_option_case(rnd: random.Random) -> dict[str, Any]:
    """A campaign invocation with one or two hostile option values."""
    case = option_case(rnd, CAMPAIGN)
    case["family"] = "campaign options"
    return finish(case)


def campaign_uncertainty_case(rnd: random.Random) -> dict[str, Any]:
    """A mutated uncertainty file (with its campaign section) through a 2-run campaign of 1 s."""
    from pathlib import Path
    from tempfile import TemporaryDirectory

    with TemporaryDirectory() as tmp:
        src = Path(tmp) / "u.yaml"
        src.write_text(UNCERTAINTY, encoding="utf-8")
        spec, label, fields, nl = mutated_yaml(rnd, src, "u.yaml")
    argv = ["simulate", "s3q-prototype", "s3q-hover", "--runs", "2", "--workers", "0", "--duration", "1",
            "--uncertainty", "{tmp}/u.yaml", "--out", "{tmp}/out", "--json"]  # fmt: skip
    return finish({
        "family": "campaign uncertainty", "command": "simulate", "description": label, "argv": argv,
        "files": {"u.yaml": spec}, "expect_names": ["u.yaml"], "expect_fields": fields, "newline_input": nl,
    })  # fmt: skip


def valid_uncertainty() -> dict[str, Any]:
    """The unmutated file, parsed (a check that the family starts from a valid input)."""
    doc = yaml.safe_load(UNCERTAINTY)
    assert isinstance(doc, dict)
    return doc


__all__ = ["CAMPAIGN", "UNCERTAINTY", "campaign_option_case", "campaign_uncertainty_case", "text_spec"]
