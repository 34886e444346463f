"""The outputs of a campaign besides ``results.csv``: ``summary.json``, ``report.html`` and the worst runs' files.

``summary.json`` holds the success rate (``success_rate``, its Wilson 95 % interval
``success_wilson95.low`` / ``.high``, the criterion, the counts) and, per metric,
``metrics.<metric>.{n, mean, p50, p95, p99, max, min}`` (null without a finite value; never
NaN); ``--require`` reads these keys. ``report.html`` shows the success rate with its interval,
a histogram and the empirical CDF of each main metric, and the worst runs, each with the
scenario file written for it in ``worst/`` and the ``smqtool simulate`` command that flies it.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from rich.markup import escape

from smqtool._atomic import write_text_atomic
from smqtool.campaign.reproduce import write_reproduction
from smqtool.campaign.result import CampaignResult, RunRow
from smqtool.campaign.resume import Interrupted
from smqtool.campaign.spec import CampaignSpec
from smqtool.campaign.summary import SuccessCriterion
from smqtool.report.figure_io import figure_png
from smqtool.report.serialize import dumps

__all__ = [
    "MAIN_METRICS",
    "campaign_html",
    "campaign_lines",
    "interrupted_message",
    "plot_distribution",
    "summary_document",
    "write_campaign_outputs",
]

#: The metrics plotted in every report (those a run reports), then the success thresholds' own.
MAIN_METRICS = ("position_rms_m", "position_max_m", "attitude_rms_deg", "attitude_max_deg")


def summary_document(
    spec: CampaignSpec, result: CampaignResult, worst: Sequence[tuple[int, Path, str]]
) -> dict[str, Any]:
    """The ``summary.json`` document (module docstring); ``worst``: (run, scenario file, command)."""
    s = result.summary
    by_run = {r.run: r for r in result.rows}
    return {
        "design": spec.platform.name,
        "task": spec.task.spec.name,
        "scenario": spec.scenario.name,
        "plant": spec.plant,
        "uncertainty": spec.uncertainty.source if spec.uncertainty is not None else None,
        "runs": s.runs,
        "base_seed": spec.base_seed,
        "criterion": s.criterion,
        "successes": s.successes,
        "success_rate": s.success_rate,
        "success_wilson95": {"low": s.wilson95[0], "high": s.wilson95[1]},
        "statuses": dict(sorted(s.statuses.items())),
        "outcomes": dict(sorted(s.outcomes.items())),
        "metrics": {k: v.to_dict() for k, v in s.metrics.items()},
        "worst": [
            {
                "run": k,
                "seed": by_run[k].seed,
                "status": by_run[k].status,
                "outcome": by_run[k].outcome,
                "success": by_run[k].success,
                "position_max_m": by_run[k].metrics.get("position_max_m"),
                "parameters": by_run[k].params,
                "scenario_file": str(p),
                "command": cmd,
            }
            for k, p, cmd in worst
        ],  # fmt: skip
    }


def plot_distribution(
    name: str, values: Sequence[float], threshold: float | None = None, which: str = "runs"
) -> Figure:
    """Histogram and empirical CDF of one metric over the runs (finite values; a threshold as a line).

    ``which`` names the runs shown in the titles (the report shows the completed runs: a diverged run's
    figures, up to its divergence, would set the scale).
    """
    x = np.sort(np.array([v for v in values if np.isfinite(v)], dtype=float))
    fig = Figure(figsize=(9.0, 3.2))
    ax1, ax2 = fig.subplots(1, 2)
    if x.size:
        ax1.hist(x, bins=min(40, max(5, int(np.sqrt(x.size)))), color="tab:blue", alpha=0.8)
        ax2.step(x, np.arange(1, x.size + 1) / x.size, where="post", color="tab:blue")
    for ax in (ax1, ax2):
        if threshold is not None:
            ax.axvline(threshold, color="tab:red", ls="--", lw=1.0, label="success threshold")
        ax.set_xlabel(name)
        ax.grid(alpha=0.3)
    ax1.set_ylabel("runs")
    ax2.set_ylabel("fraction of runs <= x")
    ax2.set_ylim(0.0, 1.02)
    ax1.set_title(f"{name}: histogram ({x.size} {which})", fontsize=10)
    ax2.set_title(f"{name}: empirical CDF", fontsize=10)
    fig.tight_layout()
    return fig


def _fmt(v: Any) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _worst_rows(rows: dict[int, RunRow], worst: Sequence[tuple[int, Path, str]]) -> list[str]:
    out = ["<table><tr><th>run</th><th>seed</th><th>outcome</th><th>success</th><th>position_max_m</th>"
           "<th>drawn parameters</th><th>reproduce</th></tr>"]  # fmt: skip
    for k, _, cmd in worst:
        r = rows[k]
        params = ", ".join(f"{n} = {_fmt(v)}" for n, v in r.params.items()) or "none"
        reason = f" ({r.reason})" if r.reason else ""
        out.append(
            f"<tr><td>{k}</td><td>{r.seed}</td><td>{html.escape(r.outcome + reason)}</td>"
            f"<td>{'yes' if r.success else 'no'}</td><td>{_fmt(r.metrics.get('position_max_m'))}</td>"
            f"<td>{html.escape(params)}</td>"
            f"<td><code>{html.escape(cmd)}</code></td></tr>"
        )
    out.append("</table>")
    return out


def campaign_html(spec: CampaignSpec, result: CampaignResult, worst: Sequence[tuple[int, Path, str]],
                  criterion: SuccessCriterion | None = None, dpi: int | None = None) -> str:  # fmt: skip
    """One self-contained page: the success rate with its interval, the distributions, the worst runs."""
    s = result.summary
    thresholds = {t.figure: t.value for t in reversed(criterion.thresholds)} if criterion is not None else {}
    shown = [m for m in dict.fromkeys([*MAIN_METRICS, *thresholds]) if m in s.metrics]
    rows = {r.run: r for r in result.rows}
    summary = [
        ("design / task / scenario", f"{spec.platform.name} / {spec.task.spec.name} / {spec.scenario.name}"),
        ("plant", spec.plant),
        ("uncertainty", spec.uncertainty.source if spec.uncertainty is not None else "none"),
        ("runs", f"{s.runs} (seeds {spec.base_seed} to {spec.base_seed + s.runs - 1})"),
        ("success criterion", s.criterion),
        (
            "success rate",
            f"{s.success_rate:.4f} ({s.successes} of {s.runs}); Wilson 95 % interval "
            f"[{s.wilson95[0]:.4f}, {s.wilson95[1]:.4f}]",
        ),  # fmt: skip
        ("outcomes", ", ".join(f"{n} {k}" for k, n in sorted(s.outcomes.items()))),
    ]
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>Campaign {html.escape(spec.platform.name)} on {html.escape(spec.task.spec.name)}</title>",
        "<style>body{font-family:sans-serif;margin:2em;max-width:1400px} td,th{padding:2px 8px;font-size:13px;"
        "text-align:left;vertical-align:top} table{border-collapse:collapse} tr:nth-child(even){background:#f3f3f3}"
        " img{max-width:100%} code{font-size:12px}</style></head><body>",
        f"<h1>Campaign: {html.escape(spec.platform.name)} on {html.escape(spec.task.spec.name)}</h1><table>",
    ]
    parts += [f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in summary]
    done = sum(r.completed for r in result.rows)
    parts.append(f"</table><h2>Distributions over the {done} completed runs</h2>")
    for m in shown:
        vals = [float(v) for r in result.rows if r.completed and isinstance(v := r.metrics.get(m), int | float)]
        png = figure_png(plot_distribution(m, vals, thresholds.get(m), "completed runs"), dpi=dpi or 80)
        parts.append(f'<img src="data:image/png;base64,{base64.b64encode(png).decode("ascii")}"/>')
    parts.append(f"<h2>The {len(worst)} worst runs</h2>")
    parts += _worst_rows(rows, worst)
    parts.append("</body></html>\n")
    return "\n".join(parts)


def write_campaign_outputs(
    spec: CampaignSpec,
    result: CampaignResult,
    out: Path,
    criterion: SuccessCriterion | None = None,
    dpi: int | None = None,
) -> dict[str, Path]:
    """Write ``worst/run-<k>.yaml``, ``summary.json`` and ``report.html`` into ``out``.

    Returns
    -------
    dict of str to Path
        ``{"summary": ..., "report": ..., "worst": <folder>}``.
    """
    worst = [(k, *write_reproduction(spec, k, out / "worst")) for k in result.summary.worst]
    summary = write_text_atomic(out / "summary.json", dumps(summary_document(spec, result, worst)) + "\n")
    report = write_text_atomic(out / "report.html", campaign_html(spec, result, worst, criterion, dpi))
    return {"summary": summary, "report": report, "worst": out / "worst"}


def campaign_lines(spec: CampaignSpec, result: CampaignResult, where: str, files: Mapping[str, Path]) -> list[str]:
    """The terminal lines of a finished campaign (rich markup): where it ran, the success rate, the main metrics, files.

    ``where`` is the backend's description; ``files`` maps ``results``, ``summary``, ``report``, ``worst`` to paths.
    """
    s = result.summary
    lines = [
        f"simulated: {escape(where)}",
        f"{s.runs} runs ({result.evaluated} simulated, {result.resumed} resumed); success ({escape(s.criterion)}): "
        f"[bold]{s.success_rate:.4f}[/bold] ({s.successes} of {s.runs}), Wilson 95 % "
        f"[{s.wilson95[0]:.4f}, {s.wilson95[1]:.4f}]",
    ]
    for key in ("position_max_m", "attitude_max_deg"):
        st = s.metrics.get(key)
        if st is not None and st.n:
            lines.append(f"  {key}: mean {st.mean:.4g}, p95 {st.p95:.4g}, p99 {st.p99:.4g}, max {st.max:.4g}")
    lines += [f"wrote {what}: {escape(str(files[what]))}" for what in ("results", "summary", "report", "worst")
              if what in files]  # fmt: skip
    return lines


def interrupted_message(state: Interrupted) -> str:
    """The one line of an interrupted campaign: which rows are kept, which outputs were removed, how to resume."""
    k, total, path = state.kept, state.total, state.table
    removed = f" ({', '.join(state.removed)} removed: they are written once every row is done)" if state.removed else ""
    if k == 0:
        return f"interrupted before any run finished: nothing was written{removed}"
    if k < total:
        return f"interrupted: {k} of {total} rows are kept in {path}{removed}; rerun the same command to resume"
    return (
        f"interrupted while writing the outputs: all {total} rows are kept in {path}{removed}; rerun the same "
        "command to write summary.json and report.html (nothing is simulated again)"
    )
