"""Campaign specs: what a Monte Carlo campaign flies, and what it draws (plain frozen dataclasses).

A campaign flies one design on one task under one scenario ``runs`` times. Run ``k`` uses the
seed ``base_seed + k`` (``base_seed`` is the scenario's ``seed``) and draws its parameters from
an uncertainty file (:mod:`smqtool.robust.uncertainty_file`), uniformly in each interval and box.
An uncertainty file may carry a ``campaign`` section, read here only (strict schema)::

    campaign:
      fault: {window_s: [4, 20], mode: dead, detected_after_s: 0.1}   # with faults: {count: 1}
      gusts: {force_std_N: [0, 0.6], torque_std_Nm: [0, 0.2]}          # OU gust intensity, 1-sigma

* ``fault``: the failure instant of each failing quadrotor is uniform in ``window_s`` [s]
  (default: the whole run, ``[0, duration)``); ``mode`` is ``dead`` (default), ``stuck`` or
  ``weak`` (then ``thrust_scale`` in (0, 1] is required); ``detected_after_s`` >= 0 is the
  detection delay (omitted: never detected). Which quadrotors fail is drawn uniformly among
  the design's (``faults.count`` of them, distinct).
* ``gusts``: the scenario's ``disturbance.force_std`` [N] and ``torque_std`` [N m] drawn
  uniformly in the intervals (omitted: the scenario's values).

The uncertainty keys enter the run's scenario as: ``payload`` -> the scenario's payload (true
plant only), ``mass_scale`` / ``inertia_scale`` -> its mismatch (replacing the scenario's
values), ``thrust_scale`` -> its ``thrust_scale`` (one factor for every rotor, in (0, 1]),
``disturbance`` -> a constant wrench over the whole run (an event at the CoM in the file's
frame), ``faults.count`` -> that many failures. ``joint_range_deg_delta`` and per-quadrotor
thrust intervals are refused: the simulated plants cannot represent them.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from smqtool import __version__
from smqtool.errors import DesignError
from smqtool.io.loader import load_yaml
from smqtool.io.locate import resolve_named_file
from smqtool.io.schema import Reader, join
from smqtool.model.platform import Platform
from smqtool.robust.spec import Interval, Uncertainty
from smqtool.robust.uncertainty_file import check_against, parse_uncertainty, uncertainty_dir
from smqtool.simulation.scenario.spec import FaultMode, ScenarioSpec
from smqtool.trajectory.tasks.task import Task

__all__ = ["MAX_RUNS", "CampaignDraws", "CampaignSpec", "load_campaign_uncertainty", "run_duration"]

#: Largest number of runs of one campaign.
MAX_RUNS = 1_000_000


@dataclass(frozen=True)
class CampaignDraws:
    """The ``campaign`` section of an uncertainty file (module docstring).

    Attributes
    ----------
    fault_window : Interval or None
        Failure instants are uniform in it [s]; None: the whole run.
    fault_mode : FaultMode
    fault_thrust_scale : float
        ``weak`` faults only (else 1.0).
    detected_after : float or None
        Detection delay [s]; None: never detected.
    force_std, torque_std : Interval or None
        Gust intensity intervals [N], [N m]; None: the scenario's value.
    """

    fault_window: Interval | None = None
    fault_mode: FaultMode = FaultMode.DEAD
    fault_thrust_scale: float = 1.0
    detected_after: float | None = None
    force_std: Interval | None = None
    torque_std: Interval | None = None


@dataclass(frozen=True)
class CampaignSpec:
    """Everything that decides a campaign's rows.

    Attributes
    ----------
    platform : Platform
    task : Task
    scenario : ScenarioSpec
        The base scenario (``--duration`` applied); its ``seed`` is the base seed.
    plant, solver : str
    runs : int
    uncertainty : Uncertainty or None
    draws : CampaignDraws
    design_ref : str
        The design as the user named it (file or bundled name), for the reproduction commands.
    task_ref, scenario_ref : str
        The same for the task and the scenario ("" without a scenario).
    scenario_doc : dict
        The base scenario file's mapping ({} without a scenario): the reproduction files start from it.
    inputs : tuple of Path
        The input files whose contents decide the rows (hashed into :meth:`fingerprint`).
    """

    platform: Platform
    task: Task
    scenario: ScenarioSpec
    plant: str = "rigid"
    solver: str = "auto"
    runs: int = 1
    uncertainty: Uncertainty | None = None
    draws: CampaignDraws = field(default_factory=CampaignDraws)
    design_ref: str = ""
    task_ref: str = ""
    scenario_ref: str = ""
    scenario_doc: dict[str, Any] = field(default_factory=dict)
    inputs: tuple[Path, ...] = ()

    @property
    def base_seed(self) -> int:
        """The seed of run 0 (run k: ``base_seed + k``)."""
        return self.scenario.seed

    @property
    def duration(self) -> float:
        """Simulated time of every run [s]."""
        return run_duration(self.scenario, self.task)

    def fingerprint(self) -> str:
        """A hash of everything that decides a row but the run index (the ``key`` column; resume)."""
        h = hashlib.sha256(f"smqtool {__version__}|{self.plant}|{self.solver}".encode())
        for p in self.inputs:
            try:
                h.update(Path(p).read_bytes())
            except OSError:
                h.update(str(p).encode())
        for part in (self.scenario, self.uncertainty, self.draws, self.task.spec.name, self.platform.name):
            h.update(repr(part).encode())
        return h.hexdigest()[:16]


def run_duration(scenario: ScenarioSpec, task: Task) -> float:
    """The simulated time of a run: the scenario's ``duration``, else the task's [s]."""
    return float(scenario.duration if scenario.duration is not None else task.duration)


def _interval(r: Reader, node: Any, path: str, lo: float, hi: float) -> Interval:
    if not isinstance(node, list) or len(node) != 2:
        raise r.fail(path, "must be an interval [lo, hi] of two numbers")
    a = r.number(node[0], join(path, 0), ge=lo, le=hi)
    b = r.number(node[1], join(path, 1), ge=lo, le=hi)
    if a > b:
        raise r.fail(path, f"is empty: lo = {a:g} > hi = {b:g}")
    return (a, b)


def _fault_section(r: Reader, node: Any, kw: dict[str, Any]) -> None:
    fp = "campaign.fault"
    f = r.mapping(node, fp, required=(), optional=("window_s", "mode", "detected_after_s", "thrust_scale"))
    if "window_s" in f:
        kw["fault_window"] = _interval(r, f["window_s"], join(fp, "window_s"), 0.0, 1e6)
    mode = FaultMode.DEAD
    if "mode" in f:
        text = r.string(f["mode"], join(fp, "mode"))
        modes = [m.value for m in FaultMode]
        if text not in modes:
            raise r.fail(join(fp, "mode"), f"must be one of {', '.join(modes)}, got {text[:40]!r}")
        mode = FaultMode(text)
    kw["fault_mode"] = mode
    if "thrust_scale" in f:
        if mode is not FaultMode.WEAK:
            raise r.fail(join(fp, "thrust_scale"), f"is used by mode weak only, not {mode.value}")
        kw["fault_thrust_scale"] = r.number(f["thrust_scale"], join(fp, "thrust_scale"), gt=0, le=1)
    elif mode is FaultMode.WEAK:
        raise r.fail(join(fp, "thrust_scale"), "required key is missing (mode weak)")
    if "detected_after_s" in f:
        kw["detected_after"] = r.number(f["detected_after_s"], join(fp, "detected_after_s"), ge=0)


def parse_campaign_section(node: Any, source: str) -> CampaignDraws:
    """Validate the ``campaign`` section of an uncertainty file (module docstring)."""
    r = Reader(source)
    top: Mapping[str, Any] = r.mapping(node, "campaign", required=(), optional=("fault", "gusts"))
    kw: dict[str, Any] = {}
    if "fault" in top:
        _fault_section(r, top["fault"], kw)
    if "gusts" in top:
        g = r.mapping(top["gusts"], "campaign.gusts", required=(), optional=("force_std_N", "torque_std_Nm"))
        for key, attr in (("force_std_N", "force_std"), ("torque_std_Nm", "torque_std")):
            if key in g:
                kw[attr] = _interval(r, g[key], join("campaign.gusts", key), 0.0, 1e4)
    return CampaignDraws(**kw)


def load_campaign_uncertainty(spec: str | Path) -> tuple[Uncertainty, CampaignDraws, Path]:
    """An uncertainty file (by path or bundled name) with its optional ``campaign`` section.

    Raises
    ------
    DesignError
        Naming the file and the field.
    """
    path = resolve_named_file(spec, uncertainty_dir(), "uncertainty file", DesignError)
    doc = load_yaml(path, DesignError)
    section: Any = None
    if isinstance(doc, dict) and "campaign" in doc:
        doc = dict(doc)
        section = doc.pop("campaign")
    u = parse_uncertainty(doc, str(path))
    draws = parse_campaign_section(section, str(path)) if section is not None else CampaignDraws()
    return u, draws, path


def check_campaign(u: Uncertainty | None, draws: CampaignDraws, platform: Platform, scenario: ScenarioSpec,
                   duration: float) -> None:  # fmt: skip
    """The parts of an uncertainty file a campaign cannot or may not draw for this design and run.

    Raises
    ------
    DesignError
        Naming the uncertainty file and the field.
    """
    if u is None:
        return
    check_against(u, platform)
    src = u.source
    if u.joint_range_delta != (0.0, 0.0):
        raise DesignError(
            src, "joint_range_deg_delta", "a campaign cannot draw it (the plants keep the design's joints)"
        )
    if set(u.thrust_scale) - {"*"}:
        raise DesignError(src, "thrust_scale", "a campaign draws one factor for every rotor: give one interval")
    if "*" in u.thrust_scale and u.thrust_scale["*"][1] > 1.0:
        raise DesignError(src, "thrust_scale", "a campaign draws the true rotors' fraction of thrust: must be <= 1")
    if u.fault_count and scenario.faults:
        raise DesignError(src, "faults.count", f"the scenario {scenario.name} already has faults; use one without")
    w = draws.fault_window
    if w is not None and not w[1] < duration:
        raise DesignError(src, "campaign.fault.window_s", f"must lie within the run [0, {duration:g}) s, got {w[1]:g}")
