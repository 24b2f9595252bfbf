"""pytwinworm.plot and `python -m pytwinworm report OUTDIR`."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

import pytwinworm as tw  # noqa: E402
from pytwinworm import plot  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


def test_each_plot_returns_a_figure(paper2):
    from matplotlib.figure import Figure

    traces = [tw.simulate(tw.Plant(), c, 1.0, 0.5, 1) for c in (tw.PD(), tw.Fuzzy2())]
    table = tw.run_table(targets_per_class=1, repeats=1)
    figures = [plot.fuzzy_surface(paper2, n=41), plot.memberships(paper2),
               plot.response(traces), plot.response(traces[1]),
               plot.friction_profile(tw.Plant(), targets=5),
               plot.friction_profile(span=(0.0, 6.28)), plot.table_bars(table)]
    for fig in figures:
        assert isinstance(fig, Figure) and fig.axes
        matplotlib.pyplot.close(fig)
    with pytest.raises(ValueError, match="two inputs"):
        plot.fuzzy_surface(tw.fuzzy.paper_one_input())


def test_compliant_response_draws_angles_and_spring_torques():
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    t = tw.simulate(tw.Plant(compliant=True), tw.Fuzzy2(), 1.0, 0.5, 1)
    fig = plot.compliant_response(t)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    ax_e, ax_t = fig.axes
    assert all(isinstance(a, Axes) for a in fig.axes)
    assert [line.get_label() for line in ax_e.get_lines()][:3] == [
        "wheel (encoder)", "worm group", "rotor"]
    labels = [line.get_label() for line in ax_t.get_lines()]
    assert any("shaft" in x for x in labels) and any("mesh" in x for x in labels)
    # The drawn data are the trace's: the mesh torque line is mesh_torque over time.
    mesh = next(line for line in ax_t.get_lines() if "mesh" in line.get_label())
    assert np.array_equal(mesh.get_ydata(), t.mesh_torque)
    matplotlib.pyplot.close(fig)
    # Into given axes.
    f2, axes = matplotlib.pyplot.subplots(2, 1)
    assert plot.compliant_response(t, ax=axes) is f2
    matplotlib.pyplot.close(f2)
    with pytest.raises(ValueError, match="compliant drive"):
        plot.compliant_response(tw.simulate(tw.Plant(), tw.PD(), 1.0, 0.1, 1))


def test_report_command_writes_its_files(tmp_path):
    out = tmp_path / "report"
    done = subprocess.run([sys.executable, "-m", "pytwinworm", "report", str(out),
                           "--targets", "2", "--repeats", "1", "--sweep-targets", "1",
                           "--sweep-repeats", "1", "--sweep-seeds", "1", "--sweep-steps", "2",
                           "--quiet"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    from pytwinworm.report import FILES

    for name in FILES:
        data = (out / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000, name
    page = (out / "report.md").read_text(encoding="utf-8")
    assert "## Table 1" in page and "| friction-increase | fuzzy2 |" in page
    assert "on the compliant drive: final error" in page
    # The sweep: its findings and its table, one line per (axis, value): 11 + 11 + 3 x 2.
    assert "## What explains the paper's numbers: the sweep" in page
    assert "Over the 28 swept values PDF's untuned-class average runs from" in page
    sweep_lines = [x for x in page.splitlines()
                   if x.startswith(("| pole-", "| mesh-", "| dead-", "| dynamic-"))]
    assert len(sweep_lines) == 28
    assert "| paper | – | – |" in page
    for name in FILES:
        assert f"]({name})" in page
    assert str(out / "report.md") in done.stdout


def test_report_command_rejects_bad_arguments(tmp_path):
    done = subprocess.run([sys.executable, "-m", "pytwinworm", "report", str(tmp_path),
                           "--targets", "0", "--quiet"], capture_output=True, text=True)
    assert done.returncode == 2 and "targets_per_class" in done.stderr
