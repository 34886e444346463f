"""The documentation gallery: figures of the bundled designs drawn by smqtool's own plot functions.

``python scripts/gallery.py OUT [--quick]`` writes ``OUT/gallery.md`` and its figures under
``OUT/gallery/``. :func:`smqtool.docs.build` runs it into the staged copy of ``docs/`` on every
build, so the gallery cannot drift from the code: each figure is computed now, from the bundled
files, by the same functions the commands call (``feasible-set plot``, ``certify-trajectory --out``,
``simulate``, ``design sweep``).

``--readme docs/img`` also refreshes the README's four figures (``docs/img/readme-*.png``) from the
full gallery.

``--quick`` draws the same kinds of figure with less work (the two prototypes' sets at 200
support directions, a 64-candidate sweep, the hover task's certification) for the test that
builds the site; the full gallery draws every bundled design at the commands' defaults.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Figure:
    """One gallery figure: its file under ``gallery/``, caption, and the command that draws it."""

    file: str
    caption: str
    command: str


def _save(fig: object, path: Path, dpi: int) -> None:
    from smqtool.report.figure_io import save_figure

    save_figure(fig, path, dpi=dpi)  # type: ignore[arg-type]


def sets_figures(out: Path, quick: bool) -> list[Figure]:
    """Feasible force and moment sets (Fig. 4 style) of the bundled designs."""
    from smqtool.io import bundled_designs, load_design
    from smqtool.report.feasible_plot import plot_feasible_sets
    from smqtool.wrenchset import feasible_sets

    names = ["s3q-prototype", "s2q-prototype"] if quick else bundled_designs()
    figs = []
    for name in names:
        d = load_design(name)
        sets = feasible_sets(d.platform, directions=200, refine=1) if quick else feasible_sets(d.platform)
        _save(plot_feasible_sets(sets), out / f"sets-{name}.png", dpi=60)
        figs.append(
            Figure(
                f"sets-{name}.png", f"Feasible force and moment sets of `{name}`", f"smqtool feasible-set plot {name}"
            )
        )
    return figs


def certification_figures(out: Path, quick: bool) -> list[Figure]:
    """A certified task: its wrench orbit inside the sets and the per-quadrotor utilisation."""
    from smqtool.cli.certify import DEFAULT_RATE
    from smqtool.io import load_design
    from smqtool.report.certify_plot import write_certification_outputs
    from smqtool.trajectory.certify import certify
    from smqtool.trajectory.tasks.task import load_task
    from smqtool.wrenchset import feasible_sets

    task = "s3q-hover" if quick else "s3q-rectangle"
    p = load_design("s3q-prototype").platform
    cert = certify(p, load_task(task), rate=DEFAULT_RATE)
    sets = feasible_sets(p, directions=200, refine=1) if quick else feasible_sets(p)
    with tempfile.TemporaryDirectory() as tmp:
        written = write_certification_outputs(Path(tmp), p, cert, sets, dpi=60)
        paths = {k: Path(shutil.copy2(written[k], out / written[k].name)) for k in ("orbit", "plot")}
    verdict = "certified" if cert.certified else "not certified"
    cmd = f"smqtool certify-trajectory s3q-prototype {task} --out DIR"
    return [
        Figure(paths["orbit"].name, f"`{task}` on `s3q-prototype` ({verdict}): the wrench orbit inside the sets", cmd),
        Figure(paths["plot"].name, f"`{task}` on `s3q-prototype`: thrust and joint-angle utilisation", cmd),
    ]


def simulation_figures(out: Path, quick: bool) -> list[Figure]:
    """A closed-loop simulation: tracking and the commanded wrench orbit."""
    from smqtool.io import load_design
    from smqtool.report.simulation.figures import tracking_figure, wrench_orbit_figure
    from smqtool.simulation import simulate
    from smqtool.simulation.scenario.reader import load_scenario
    from smqtool.trajectory.tasks.task import load_task
    from smqtool.wrenchset import feasible_sets

    task, scenario = ("s3q-hover", "s3q-hover-lab") if quick else ("s3q-rectangle", "s3q-rectangle-lab")
    p = load_design("s3q-prototype").platform
    res = simulate(p, load_task(task), load_scenario(scenario))
    cmd = f"smqtool simulate s3q-prototype {task} --scenario {scenario}"
    _save(tracking_figure(res.series), out / f"simulate-{task}-tracking.png", dpi=60)
    sets = feasible_sets(p, directions=200, refine=1) if quick else feasible_sets(p)
    _save(wrench_orbit_figure(res, sets), out / f"simulate-{task}-orbit.png", dpi=60)
    return [
        Figure(f"simulate-{task}-tracking.png", f"`{task}` flown in closed loop (`{scenario}`): tracking", cmd),
        Figure(f"simulate-{task}-orbit.png", f"`{task}` flown in closed loop: the commanded wrench orbit", cmd),
    ]


def sweep_figures(out: Path, quick: bool) -> list[Figure]:
    """A design sweep's Pareto front (the figure ``design sweep`` writes into its report)."""
    from smqtool.report.studio import outcome_figures
    from smqtool.studio import open_backend, read_spec, run_sweep

    spec = read_spec("capability-sobol")
    budget = 64 if quick else 256
    spec = replace(spec, sampling={**(spec.sampling or {}), "samples": budget})
    with tempfile.TemporaryDirectory() as tmp, open_backend(0) as backend:
        outcome = run_sweep(spec, Path(tmp) / "sweep", backend, budget=budget)
    rows = outcome.rows
    front = np.array([r.index in set(outcome.pareto) for r in rows], dtype=bool)
    figs = outcome_figures(outcome, [o.metric for o in spec.objectives])
    _save(figs[0][1], out / "sweep-capability-sobol-pareto.png", dpi=60)
    cap = f"`capability-sobol`, {len(rows)} candidates: the Pareto front ({int(front.sum())} on it)"
    return [
        Figure(
            "sweep-capability-sobol-pareto.png",
            cap,
            f"smqtool design sweep capability-sobol (sampling.samples: {budget})",
        )
    ]


SECTIONS = (
    ("Feasible sets", sets_figures),
    ("A certified trajectory", certification_figures),
    ("A closed-loop simulation", simulation_figures),
    ("A design sweep", sweep_figures),
)


def write_gallery(root: Path, quick: bool = False) -> list[Path]:
    """Draw every gallery figure into ``root/gallery/`` and write ``root/gallery.md``.

    Parameters
    ----------
    root : Path
        The (staged) docs folder.
    quick : bool
        Fewer designs and cheaper settings (module docstring).

    Returns
    -------
    list of Path
        ``gallery.md`` first, then every figure file.
    """
    out = root / "gallery"
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Gallery",
        "",
        "Every figure on this page is drawn when the site is built (`python -m smqtool.docs build`, which runs",
        "`scripts/gallery.py`), from the bundled designs, tasks, scenarios and sweep files, by the plot",
        "functions the commands themselves call; none is a stored picture.",
        "",
    ]
    files = [root / "gallery.md"]
    for title, draw in SECTIONS:
        t0 = time.process_time()
        figs = draw(out, quick)
        lines += [f"## {title}", ""]
        for f in figs:
            lines += [f"![{f.caption}](gallery/{f.file})", "", f"*{f.caption}* — `{f.command}`", ""]
            files.append(out / f.file)
        lines += [f"<small>Drawn in {time.process_time() - t0:.1f} s CPU.</small>", ""]
    (root / "gallery.md").write_text("\n".join(lines), encoding="utf-8")
    return files


#: The README's gallery (docs/img/readme-*.png): gallery figure -> file name under docs/img.
README_FIGURES = {
    "sets-s6q-hexagon.png": "readme-sets.png",
    "s3q-rectangle-orbit.png": "readme-certified-orbit.png",
    "simulate-s3q-rectangle-tracking.png": "readme-simulation.png",
    "sweep-capability-sobol-pareto.png": "readme-pareto.png",
}


def write_readme_figures(gallery: Path, img: Path) -> list[Path]:
    """Copy the README's four figures from a full gallery (``gallery/``) into ``img`` (docs/img)."""
    return [Path(shutil.copy2(gallery / src, img / dst)) for src, dst in README_FIGURES.items()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="folder that receives gallery.md and gallery/")
    ap.add_argument("--quick", action="store_true", help="fewer designs, cheaper settings")
    ap.add_argument(
        "--readme", type=Path, default=None, help="also copy the README's figures into this folder (docs/img)"
    )
    args = ap.parse_args(argv)
    for p in write_gallery(args.out, args.quick):
        print(p)
    if args.readme is not None:
        if args.quick:
            ap.error("--readme needs the full gallery (no --quick)")
        for p in write_readme_figures(args.out / "gallery", args.readme):
            print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
