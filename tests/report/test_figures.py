"""Report figures: functions of data returning a Figure; saving is the caller's (save_figure, figure_png)."""

from __future__ import annotations

import os
import struct
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.figure import Figure

from smqtool.report.feasible_plot import plot_feasible_sets
from smqtool.report.figure_io import figure_png, save_figure
from smqtool.report.simulation.outputs import (
    actuator_figure,
    lyapunov_figure,
    multibody_figure,
    tracking_figure,
    wrench_orbit_figure,
)
from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets


def _png_size(data: bytes) -> tuple[int, int]:
    """Width and height from the PNG IHDR chunk (read independently of matplotlib)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_importing_report_modules_sets_no_backend_and_no_pyplot():
    code = (
        "import os, sys\n"
        "import smqtool.report.simulation.outputs, smqtool.report.feasible_plot, smqtool.report.certify_plot\n"
        "import smqtool.report.topp_plot, smqtool.report.figure_io, smqtool.report.studio, smqtool.report.compare\n"
        "print('MPLBACKEND' in os.environ, 'matplotlib.pyplot' in sys.modules)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False"]


def test_simulation_figures_are_figures_of_the_data(synthetic):
    platform, res = synthetic()
    s = res.series
    for fig, size, n_axes in (
        (tracking_figure(s), (11, 6), 4),
        (actuator_figure(s, platform, res.quadrotor_names), (11, 3.6), 2),
        (lyapunov_figure(s), (11, 3.2), 2),  # V [J] and k_v |e|^2 [W]: one unit per axis
    ):
        assert isinstance(fig, Figure)
        assert tuple(fig.get_size_inches()) == pytest.approx(size)
        assert len(fig.axes) == n_axes
    line = tracking_figure(s).axes[0].lines[0]  # first position component, N, against t
    np.testing.assert_allclose(line.get_xdata(), s.t, rtol=0, atol=0)
    np.testing.assert_allclose(line.get_ydata(), s.x[:, 0], rtol=0, atol=0)


def test_figure_png_has_the_size_asked_for(synthetic):
    _, res = synthetic()
    w, h = _png_size(figure_png(lyapunov_figure(res.series), dpi=50))
    assert (w, h) == (550, 160)  # 11 x 3.2 inches at 50 dpi


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".pdf", b"%PDF"), (".svg", b"<?xml")])
def test_save_figure_writes_the_suffix_format_atomically(tmp_path, synthetic, suffix, magic):
    _, res = synthetic()
    target = tmp_path / "a" / "b" / f"fig{suffix}"  # missing parents are created
    assert save_figure(lyapunov_figure(res.series), target, dpi=40) == target
    assert target.read_bytes().startswith(magic)
    assert sorted(p.name for p in target.parent.iterdir()) == [target.name]  # no temporary file left


def test_save_figure_refuses_an_unknown_format_and_writes_nothing(tmp_path, synthetic):
    _, res = synthetic()
    with pytest.raises(ValueError, match="jpeg"):
        save_figure(lyapunov_figure(res.series), tmp_path / "f.jpeg")
    assert list(tmp_path.iterdir()) == []


def test_feasible_set_and_orbit_figures(synthetic):
    platform, res = synthetic()
    sets = feasible_sets(platform, directions=64, refine=1)
    fig = plot_feasible_sets(sets)
    assert isinstance(fig, Figure) and len(fig.axes) == 4
    orbit = wrench_orbit_figure(res, sets)
    # the commanded wrench samples are drawn in the force panel: ~400 at most, all feasible here
    pts = [c for c in orbit.axes[0].collections if c.get_label() == "wrench: feasible"]
    assert len(pts) == 1
    assert len(pts[0].get_offsets()) == res.series.t.size


def _offsets(fig, label):
    """Number of points drawn in each axes by the collection labelled ``label``."""
    return [sum(len(c.get_offsets()) for c in ax.collections if c.get_label() == label) for ax in fig.axes]


def test_every_infeasible_and_saturated_step_is_drawn_whatever_the_length(synthetic):
    m = 20_000  # 40 s at 500 Hz: far more samples than the ~400 drawn
    platform, res = synthetic(m=m, infeasible=(3, 12_345), saturated=(7, 8, 9, 19_999))
    sets = feasible_sets(platform, directions=64, refine=1)
    orbit = wrench_orbit_figure(res, sets)
    # 3-D force, 2-D force section, 3-D moment, 2-D moment section: each shows both infeasible steps
    drawn = _offsets(orbit, "wrench: infeasible") + _offsets(orbit, "wrench: infeasible (projected)")
    assert drawn == [2, 0, 2, 0, 0, 2, 0, 2]
    assert sum(_offsets(orbit, "wrench: saturated")) == 2 * 4
    assert sum(_offsets(orbit, "wrench: feasible")) < 2 * 500  # decimated: about 400 per panel
    s = res.series
    for fig in (tracking_figure(s), actuator_figure(s, platform, res.quadrotor_names)):
        ticks = {ln.get_label(): ln.get_xdata() for ax in fig.axes for ln in ax.lines if "step (" in ln.get_label()}
        np.testing.assert_array_equal(ticks["infeasible step (2)"], s.t[[3, 12_345]])
        np.testing.assert_array_equal(ticks["saturated step (4)"], s.t[[7, 8, 9, 19_999]])


def test_long_traces_are_decimated_for_display_without_losing_their_peaks(synthetic):
    platform, res = synthetic(m=20_000)
    s = res.series
    fig = actuator_figure(s, platform, res.quadrotor_names)
    q1 = fig.axes[0].lines[0]
    assert len(q1.get_xdata()) < 2000
    thrust = s.thrust_use[:, 0] * platform.max_thrust[0]
    assert q1.get_ydata().max() == thrust.max() and q1.get_ydata().min() == thrust.min()


def test_coinciding_quadrotor_traces_differ_in_line_style(synthetic):
    platform, res = synthetic()
    fig = actuator_figure(res.series, platform, res.quadrotor_names)
    styles = [ln.get_linestyle() for ln in fig.axes[1].lines[: platform.n]]
    assert len(set(styles)) == platform.n


def test_stop_figure_of_a_multibody_run(synthetic):
    platform, res = synthetic(stops=True)
    fig = multibody_figure(res.series, platform, res.quadrotor_names)
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(), res.series.stop_torque[:, 0])
    _, rigid = synthetic()
    with pytest.raises(ValueError, match="stop torques"):
        multibody_figure(rigid.series, platform, rigid.quadrotor_names)
