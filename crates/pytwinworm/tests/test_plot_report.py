"""pytwinworm.plot and `python -m pytwinworm report OUTDIR`."""

from __future__ import annotations

import subprocess
import sys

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


def test_report_command_writes_its_files(tmp_path):
    out = tmp_path / "report"
    done = subprocess.run([sys.executable, "-m", "pytwinworm", "report", str(out),
                           "--targets", "2", "--repeats", "1", "--quiet"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    from pytwinworm.report import FILES

    for name in FILES:
        data = (out / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000, name
    page = (out / "report.md").read_text(encoding="utf-8")
    assert "## Table 1" in page and "| friction-increase | fuzzy2 |" in page
    for name in FILES:
        assert f"]({name})" in page
    assert str(out / "report.md") in done.stdout


def test_report_command_rejects_bad_arguments(tmp_path):
    done = subprocess.run([sys.executable, "-m", "pytwinworm", "report", str(tmp_path),
                           "--targets", "0", "--quiet"], capture_output=True, text=True)
    assert done.returncode == 2 and "targets_per_class" in done.stderr
