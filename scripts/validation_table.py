"""Run every bundled scenario on the rigid, quadrotors and mujoco plants and print a markdown table.

Each scenario file's header comment names its design and task (``Use with: DESIGN TASK``); the
scenario's own duration is used. Columns: RMS and largest position error [cm], RMS and largest
attitude error [deg], largest quadrotor tilt [deg], time on the joint stops (the largest over the
joints, mujoco only) [s], infeasible commands (control steps), status, and the process CPU time of
the run [s].

Usage::

    python scripts/validation_table.py [--only SCENARIO ...] [--plants rigid quadrotors mujoco]
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

from smqtool.io.loader import load_design
from smqtool.simulation import simulate
from smqtool.simulation.scenario.reader import load_scenario
from smqtool.trajectory.tasks.task import load_task

SCENARIOS = Path(__file__).resolve().parent.parent / "designs" / "scenarios"
PLANTS = ("rigid", "quadrotors", "mujoco")


def use_with(path: Path) -> tuple[str, str]:
    """(design, task) from the header comment's ``Use with: DESIGN TASK`` line."""
    header = " ".join(ln.lstrip("# ") for ln in path.read_text().splitlines() if ln.startswith("#"))
    m = re.search(r"Use with:\s+(\S+)\s+([A-Za-z0-9_.-]+?)[.,]?(?:\s|$)", header)
    if m is None:
        raise SystemExit(f"{path}: no 'Use with: DESIGN TASK' in the header comment")
    return m.group(1), m.group(2)


def row(path: Path, plant: str) -> str:
    design, task = use_with(path)
    sc = load_scenario(path)
    c0 = time.process_time()
    r = simulate(load_design(design).platform, load_task(task), sc, plant=plant)
    cpu = time.process_time() - c0
    m = r.metrics
    stops = "-" if m.joint_time_on_stop_s is None else f"{max(m.joint_time_on_stop_s):.2f}"
    status = str(m.status.value if hasattr(m.status, "value") else m.status)
    if m.reason:
        status += f" ({m.reason})"
    return (
        f"| {sc.name} | {design} / {task} | {plant} | {100 * m.position_rms_m:.2f} | {100 * m.position_max_m:.2f} "
        f"| {m.attitude_rms_deg:.2f} | {m.attitude_max_deg:.2f} | {max(m.peak_tilt_deg):.1f} | {stops} "
        f"| {m.infeasible_steps} | {status} | {cpu:.1f} |"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None, help="scenario names (default: every bundled scenario)")
    ap.add_argument("--plants", nargs="*", default=list(PLANTS), choices=PLANTS)
    args = ap.parse_args(argv)
    paths = sorted(SCENARIOS.glob("*.yaml"))
    if args.only:
        paths = [p for p in paths if p.stem in args.only]
    print(
        "| scenario | design / task | plant | RMS pos [cm] | max pos [cm] | RMS att [deg] | max att [deg] "
        "| max tilt [deg] | on stops [s] | infeasible steps | status | CPU [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for p in paths:
        for plant in args.plants:
            print(row(p, plant), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
