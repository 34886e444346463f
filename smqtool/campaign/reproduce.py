"""The single run behind a row: its scenario file and the ``smqtool simulate`` command that flies it.

The file is the campaign's scenario file (its mapping as read) with the run's seed and drawn
parameters written into the scenario keys that carry them (``seed``, ``mismatch``,
``thrust_scale``, ``payload``, ``disturbance``, ``events``, ``faults``). Numbers are written
with full precision, so ``smqtool simulate DESIGN TASK --scenario FILE`` flies exactly the run
of the row (``tests/campaign/test_reproduce.py`` checks the metrics).
"""

from __future__ import annotations

import copy
import shlex
from pathlib import Path
from typing import Any

from smqtool._atomic import write_text_atomic
from smqtool.campaign.draws import RunDraw, draw_run
from smqtool.campaign.spec import CampaignSpec
from smqtool.io.files import dump_yaml

__all__ = ["reproduction_command", "scenario_document", "write_reproduction"]


def _vec(v: Any) -> list[float]:
    return [float(x) for x in v]


def scenario_document(spec: CampaignSpec, d: RunDraw) -> dict[str, Any]:
    """The scenario-file mapping of run ``d`` (module docstring)."""
    doc = copy.deepcopy(spec.scenario_doc)
    sc, base, p = d.scenario, spec.scenario, d.params
    doc["name"] = sc.name
    doc["description"] = f"run {d.run} (seed {d.seed}) of a campaign of {spec.runs} runs on {base.name}"
    doc["seed"] = d.seed
    if base.duration is not None:
        doc["duration"] = float(base.duration)
    mm = {k: float(getattr(sc, k)) for k in ("mass_scale", "inertia_scale") if k in p}
    if mm:
        doc["mismatch"] = {**doc.get("mismatch", {}), **mm}
    if "thrust_scale" in p:
        doc["thrust_scale"] = float(sc.thrust_scale)
    if sc.payload is not None and "payload_kg" in p:
        doc["payload"] = {"mass_kg": float(sc.payload.mass_kg), "com_m": _vec(sc.payload.com_m)}
    gusts = {k: float(getattr(sc, k)) for k, col in (("force_std", "gust_force_std_N"),
                                                     ("torque_std", "gust_torque_std_Nm")) if col in p}  # fmt: skip
    if gusts:
        doc["disturbance"] = {**doc.get("disturbance", {}), **gusts}
    if len(sc.events) > len(base.events):
        e = sc.events[-1]
        static = {"start": float(e.start), "end": float(e.end), "force": _vec(e.force), "torque": _vec(e.torque),
                  "frame": e.frame, "point": "com"}  # fmt: skip
        doc["events"] = [*doc.get("events", []), static]
    if sc.faults and not base.faults:
        doc["faults"] = [_fault_entry(f) for f in sc.faults]
    return doc


def _fault_entry(f: Any) -> dict[str, Any]:
    entry: dict[str, Any] = {"quadrotor": f"q{f.quadrotor + 1}", "at": float(f.at_s), "mode": str(f.mode.value)}
    if f.mode.value == "weak":
        entry["thrust_scale"] = float(f.thrust_scale)
    if f.detected_after_s is not None:
        entry["detected_after"] = float(f.detected_after_s)
    return entry


def reproduction_command(spec: CampaignSpec, scenario_file: Path) -> str:
    """``smqtool simulate DESIGN TASK --scenario FILE [--plant P] [--solver S]`` (shell-quoted)."""
    words = ["smqtool", "simulate", spec.design_ref, spec.task_ref, "--scenario", str(scenario_file)]
    if spec.plant != "rigid":
        words += ["--plant", spec.plant]
    if spec.solver != "auto":
        words += ["--solver", spec.solver]
    return shlex.join(words)


def write_reproduction(spec: CampaignSpec, run: int, folder: Path) -> tuple[Path, str]:
    """Write run ``run``'s scenario file into ``folder`` (``run-<k>.yaml``); returns it and its command."""
    d = draw_run(spec, run)
    head = (
        f"Run {run} of a smqtool campaign: {spec.platform.name} on {spec.task.spec.name}, plant {spec.plant}.\n"
        f"Reproduce: {reproduction_command(spec, folder / f'run-{run}.yaml')}"
    )
    path = write_text_atomic(folder / f"run-{run}.yaml", dump_yaml(scenario_document(spec, d), head))
    return path, reproduction_command(spec, path)
