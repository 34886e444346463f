"""Names of the metrics a sweep can record, constrain and optimise.

* every scalar figure of ``check-design --json``, by its dotted key
  (``max_payload_kg``, ``max_torque_Nm.yaw``, ``hover.feasible`` ...);
* feasible-set measures ``sets.force.volume`` / ``sets.moment.volume`` (the
  inner, certified polytope; ``..._outer`` the outer bound) of the projections
  U_f [N^3] and U_tau [(N m)^3];
* per task ``tasks.<name>.certified`` (bool), ``tasks.<name>.alpha`` (smallest
  uniform time scale, ``certify-trajectory --time-scale``; 0 = any speed, inf =
  impossible) and ``tasks.<name>.time_optimal_s`` (duration of the
  time-optimal retiming, ``--time-optimal``; inf = no retiming exists);
* with an ``uncertainty`` file in the sweep file: ``robust.<figure>`` (the worst case over the set of
  a capability figure, ``check-design --uncertainty``), ``tasks.<name>.robust_certified`` and
  ``tasks.<name>.robust_alpha`` (``certify-trajectory --uncertainty [--time-scale]``; inf =
  impossible);
* ``fault_tolerant`` and ``faults.<figure>.min`` (the worst failure case, ``check-design --faults``,
  for the uncertainty file's ``faults.count``, else 1).
"""

from __future__ import annotations

__all__ = [
    "CHECK_METRICS",
    "DEFAULT_METRICS",
    "FAULT_METRICS",
    "ROBUST_METRICS",
    "ROBUST_TASK_METRICS",
    "SET_METRICS",
    "TASK_METRICS",
    "task_metric",
]

#: Scalar keys of the ``check-design --json`` document (flattened with dots).
CHECK_METRICS: tuple[str, ...] = (
    "n_quadrotors",
    "mass_kg",
    "rank",
    "condition_number",
    "fully_actuated",
    "internal_force_dim",
    "hover.feasible",
    "max_payload_kg",
    "max_lateral_force_N.north",
    "max_lateral_force_N.east",
    "max_lateral_force_N.min_over_directions",
    "max_lateral_force_N.min_heading_deg",
    "max_horizontal_force_N",
    "max_torque_Nm.roll",
    "max_torque_Nm.pitch",
    "max_torque_Nm.yaw",
    "max_torque_signed_Nm.roll.negative",
    "max_torque_signed_Nm.roll.positive",
    "max_torque_signed_Nm.pitch.negative",
    "max_torque_signed_Nm.pitch.positive",
    "max_torque_signed_Nm.yaw.negative",
    "max_torque_signed_Nm.yaw.positive",
    "hover_margin",
    "hover_margin_length_m",
    "hover_margin_ray_check",
    "hover_margin_lower_bound",
    "hover_margin_stationarity",
)
#: Recorded in every results table (the figures of ``check-design``'s capability table and B(d)).
DEFAULT_METRICS: tuple[str, ...] = (
    "mass_kg",
    "rank",
    "condition_number",
    "hover.feasible",
    "max_payload_kg",
    "max_lateral_force_N.north",
    "max_lateral_force_N.east",
    "max_lateral_force_N.min_over_directions",
    "max_horizontal_force_N",
    "max_torque_Nm.roll",
    "max_torque_Nm.pitch",
    "max_torque_Nm.yaw",
    "hover_margin",
)
SET_METRICS: tuple[str, ...] = (
    "sets.force.volume",
    "sets.moment.volume",
    "sets.force.volume_outer",
    "sets.moment.volume_outer",
)
TASK_METRICS: tuple[str, ...] = ("certified", "alpha", "time_optimal_s", "robust_certified", "robust_alpha")
#: The per-task metrics that need the sweep's uncertainty file.
ROBUST_TASK_METRICS: tuple[str, ...] = ("robust_certified", "robust_alpha")
#: Worst cases over the sweep's uncertainty file (``robust.`` + the keys of check-design's ``robust`` object).
ROBUST_METRICS: tuple[str, ...] = tuple(
    f"robust.{k}"
    for k in (
        "hover_feasible", "hover_margin", "hover_margin_lower_bound", "max_payload_kg", "max_lateral_force_N.north",
        "max_lateral_force_N.east", "max_lateral_force_N.min_over_directions", "max_horizontal_force_N",
        "max_torque_Nm.roll", "max_torque_Nm.pitch", "max_torque_Nm.yaw",
    )
)  # fmt: skip
#: The worst failure case (``check-design --faults``).
FAULT_METRICS: tuple[str, ...] = (
    "fault_tolerant", "faults.hover_margin.min", "faults.max_payload_kg.min", "faults.min_lateral_force_N.min",
    "faults.rank.min",
)  # fmt: skip


def task_metric(name: str) -> tuple[str, str] | None:
    """``(task, quantity)`` of a ``tasks.<task>.<quantity>`` metric name, else None."""
    if not name.startswith("tasks."):
        return None
    task, _, quantity = name[len("tasks.") :].rpartition(".")
    if not task or quantity not in TASK_METRICS:
        return None
    return task, quantity
