"""An independent check of a planned task against its route file (no planner code involved).

It reads the route file's raw YAML (not the planner's RouteSpec) and samples the written task, read
back from disk, at 10x its certification rate (100 Hz -> 1 kHz): the closest approach to every
waypoint in order (the first and last at the task's ends), the speed there, and whether every
sample lies in the union of the corridor's boxes and polytopes.
"""

import math
from pathlib import Path

import numpy as np
import yaml

from smqtool.trajectory.tasks.task import load_task

RATE = 100.0


def independent_check(route_file: Path, task_file: Path, rate: float = RATE) -> dict:
    """Closest approach to each waypoint (in order) and the corridor, from the raw files, at 10x ``rate``."""
    doc = yaml.safe_load(route_file.read_text())
    task = load_task(task_file)
    t = np.linspace(0.0, task.duration, int(math.ceil(task.duration * rate * 10)) + 1)
    k = task.kinematics(t)
    pts = doc["points"]
    out = {"distance": [], "tolerance": [], "speed": []}
    lo = 0
    for j, p in enumerate(pts):
        d = np.linalg.norm(k.position - np.asarray(p["position"], float), axis=1)
        end = j in (0, len(pts) - 1)
        i = 0 if j == 0 else t.size - 1 if end else lo + int(np.argmin(d[lo:]))  # in order, ends at the ends
        lo = i
        out["distance"].append(float(d[i]))
        out["tolerance"].append(0.0 if end or p.get("stop") else float(p.get("tolerance_m", 0.05)))
        out["speed"].append(float(np.linalg.norm(k.velocity[i])))
    inside = np.zeros(t.size, dtype=bool)
    for reg in doc.get("corridor", []):
        if "min" in reg:
            ok = np.all(
                (k.position >= np.array(reg["min"]) - 1e-12) & (k.position <= np.array(reg["max"]) + 1e-12), axis=1
            )
        else:
            A, b = np.array(reg["A"], float), np.array(reg["b"], float)
            ok = np.all(k.position @ A.T <= b + 1e-9, axis=1)
        inside |= ok
    out["inside"] = bool(inside.all()) if doc.get("corridor") else True
    out["start"], out["end"] = k.position[0], k.position[-1]
    out["end_speeds"] = (float(np.linalg.norm(k.velocity[0])), float(np.linalg.norm(k.velocity[-1])))
    return out
