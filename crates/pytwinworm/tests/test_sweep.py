"""The lab's sweep of Table 1 from Python: `sweep_paper`, `plot.sweep_figure` and the report.

The native rows are checked against the CLI (`twinworm sweep --csv`, one line per point:
`$TWINWORM_BIN`, else `cargo run --release` as in test_mcap_logs.py) and against the lab's own
`to_csv` through the bindings (`reference_sweep`).
"""

from __future__ import annotations

import csv
import io
import math
import os
import pathlib
import shlex
import subprocess
from collections import defaultdict

import pytest

import pytwinworm as tw
from pytwinworm import _pytwinworm as native
from pytwinworm import _testing
from pytwinworm.sensitivity import CLASS_KEYS, FIGURES, paper_untuned

REPO = pathlib.Path(__file__).resolve().parents[3]
#: A tiny sweep: 2 dead-band values and the 11 rigid poles, 2 seeds, 1 x 2 moves per class.
TINY = dict(targets_per_class=1, repeats=2, seeds=2, seed=5, steps=2)
TINY_AXES = ["dead-band", "pole-rigid"]
CSV_FIGURES = ("mean", "avg_dev", "within_one", "limit_cycles")


def cli_sweep_csv(tmp: pathlib.Path) -> str:
    """`twinworm sweep --csv` of the tiny sweep."""
    binary = os.environ.get("TWINWORM_BIN")
    command = [binary] if binary else ["cargo", "run", "--release", "--quiet", "--"]
    path = tmp / "sweep.csv"
    args = ["sweep", "--quiet", "--targets", str(TINY["targets_per_class"]),
            "--repeats", str(TINY["repeats"]), "--seeds", str(TINY["seeds"]),
            "--seed", str(TINY["seed"]), "--steps", str(TINY["steps"]), "--csv", str(path)]
    for a in TINY_AXES:
        args += ["--axis", a]
    done = subprocess.run(command + args, cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, f"{shlex.join(command + args)}:\n{done.stderr}"
    return path.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def rows() -> list:
    return tw.sweep_paper(TINY_AXES, frame=False, **TINY)


def test_rows_equal_the_cli_sweep(rows, tmp_path):
    text = cli_sweep_csv(tmp_path)
    # The lab's own CSV of the same points, through the bindings, is the CLI's to the byte.
    ref_csv, rendered = _testing.reference_sweep(TINY_AXES, **TINY)
    assert ref_csv == text
    points = list(csv.DictReader(io.StringIO(text)))
    assert len(points) == (2 + 11) * TINY["seeds"]
    groups: dict = defaultdict(list)
    for p in points:
        groups[(p["axis"], float(p["value"]))].append(p)
    # One row per (axis, value), in the CLI's order.
    assert [(r["axis"], r["value"]) for r in rows] == list(groups)
    for r in rows:
        group = groups[(r["axis"], r["value"])]
        assert r["seeds"] == len(group) == TINY["seeds"] == r["tables"]
        poles = [float(p["pdf_pole"]) for p in group]
        assert r["pdf_pole"] == pytest.approx(sum(poles) / len(poles), abs=1e-9)
        assert (r["pdf_pole_min"], r["pdf_pole_max"]) == (min(poles), max(poles))
        for kind in ("fuzzy2", "pdf"):
            for cls in CLASS_KEYS:
                for fig in CSV_FIGURES:
                    xs = [float(p[f"{kind}_{cls}_{fig}"]) for p in group]
                    key = f"{kind}_{cls}_{fig}"
                    # The CSV rounds to 4 decimals.
                    assert r[key] == pytest.approx(sum(xs) / len(xs), abs=1e-4), key
                    if fig in ("mean", "avg_dev"):
                        assert r[key + "_min"] == pytest.approx(min(xs), abs=1e-4)
                        assert r[key + "_max"] == pytest.approx(max(xs), abs=1e-4)
        # The rendered table carries the row's rms distance.
        assert f"{r['rms_distance']:.2f}" in rendered
    assert "dead band 2b" in rendered and "PDF pole, rad/s, fixed (rigid wheel)" in rendered


def test_one_seed_rows_carry_the_points_rms(tmp_path):
    one = {**TINY, "seeds": 1}
    rows = tw.sweep_paper("dead-band", frame=False, **one)
    ref_csv, _ = _testing.reference_sweep("dead-band", **one)
    points = list(csv.DictReader(io.StringIO(ref_csv)))
    assert len(points) == len(rows) == 2
    for r, p in zip(rows, points):
        assert r["rms_distance"] == pytest.approx(float(p["rms_distance"]), abs=1e-4)
        assert r["value"] == float(p["value"])


def test_distances_and_verdicts_are_consistent(rows):
    paper = {}
    for cls, (fd, fm), (pd_, pm) in native.paper_table():
        key = {"friction-increase": "inc", "friction-decrease": "dec", "random": "rnd"}[cls]
        paper[("fuzzy2", key)] = (fm, fd)
        paper[("pdf", key)] = (pm, pd_)
    (mlo, mhi), _ = native.sweep_paper_ranges()
    for r in rows:
        sq = 0.0
        for (kind, cls), (pm, pdv) in paper.items():
            dm, dd = r[f"{kind}_{cls}_mean_distance"], r[f"{kind}_{cls}_avg_dev_distance"]
            assert dm == pytest.approx(r[f"{kind}_{cls}_mean"] - pm, abs=1e-12)
            assert dd == pytest.approx(r[f"{kind}_{cls}_avg_dev"] - pdv, abs=1e-12)
            sq += dm * dm + dd * dd
        assert r["rms_distance"] == pytest.approx(math.sqrt(sq / 12), abs=1e-12)
        inside = sum(mlo <= r[f"pdf_{c}_mean"] <= mhi for c in ("dec", "rnd"))
        assert r["pdf_in_range_mean"] == inside
        assert 0 <= r["pdf_best_where_tuned"] <= 2 * r["tables"]
        assert 0 <= r["fuzzy_better_elsewhere"] <= 4 * r["tables"]
        for kind in ("fuzzy2", "pdf"):
            for cls in CLASS_KEYS:
                for fig in FIGURES:
                    assert isinstance(r[f"{kind}_{cls}_{fig}"], float)
    # The pole axis runs the pole it sweeps; the dead band a tuned one.
    assert [r["pdf_pole"] for r in rows if r["axis"] == "pole-rigid"] == [
        float(p) for p in range(20, 121, 10)]


def test_axes_and_given_values():
    info = tw.sensitivity.axes(span=0.3, steps=5)
    assert [a["name"] for a in info] == list(tw.vocabulary.AXES)
    ratio = next(a for a in info if a["name"] == "dynamic-ratio")
    assert ratio["range"] == (0.3, 1.0) and ratio["values"][-1] == 1.0  # 1.04 clipped
    rows = tw.sweep_paper("dynamic-ratio", values={"dynamic-ratio": [0.5, 0.9]}, frame=False,
                          targets_per_class=1, repeats=1, seeds=1)
    assert [(r["axis"], r["value"]) for r in rows] == [("dynamic-ratio", 0.5),
                                                        ("dynamic-ratio", 0.9)]
    assert paper_untuned() == {"dec": (-13.3, 9.22), "rnd": (-17.0, 21.2)}


def test_frame_when_pandas_is_installed():
    pd = pytest.importorskip("pandas")
    args = dict(targets_per_class=1, repeats=1, seeds=1, steps=1)
    frame = tw.sweep_paper("mesh-stiffness", **args)
    assert isinstance(frame, pd.DataFrame) and len(frame) == 1
    assert frame.loc[0, "axis"] == "mesh-stiffness" and frame.loc[0, "value"] == 1e6
    assert frame.attrs["config"]["steps"] == 1
    assert frame.to_dict("records") == tw.sweep_paper("mesh-stiffness", frame=False, **args)


@pytest.mark.parametrize("kwargs, name", [
    (dict(targets_per_class=0), "targets_per_class"),
    (dict(targets_per_class=1.5), "targets_per_class"),
    (dict(targets_per_class=True), "targets_per_class"),
    (dict(repeats=0), "repeats"),
    (dict(repeats=-1), "repeats"),
    (dict(seeds=0), "seeds"),
    (dict(seed=-1), "seed"),
    (dict(seed="1"), "seed"),
    (dict(span=0.0), "span"),
    (dict(span=2.0), "span"),
    (dict(span=float("nan")), "span"),
    (dict(span="wide"), "span"),
    (dict(steps=0), "steps"),
    (dict(steps=42), "steps"),
    (dict(targets_per_class=2000, repeats=1000), "targets_per_class x repeats"),
    (dict(axes="nope"), r"axes\[0\]"),
    (dict(axes=["dead-band", "dead-band"]), r"axes\[1\]"),
    (dict(axes=[]), "axes"),
    (dict(axes=3), "axes"),
    (dict(axes=[3]), r"axes\[0\]"),
    (dict(axes="dead-band", values={"dead-band": [-1.0]}), r"values\[\"dead-band\"\]\[0\]"),
    (dict(axes="dead-band", values={"dead-band": [13.0]}), "outside its sane range"),
    (dict(axes="dynamic-ratio", values={"dynamic-ratio": [1.04]}), "values"),
    (dict(axes="dead-band", values={"dead-band": [2.0, 2.0]}), "given twice"),
    (dict(axes="dead-band", values={"dead-band": []}), "values"),
    (dict(axes="dead-band", values={"dead-band": 2.0}), "values"),
    (dict(axes="dead-band", values={"mesh-stiffness": [1e6]}), "not swept"),
    (dict(axes="dead-band", values={"nope": [1.0]}), "values"),
    (dict(axes="dead-band", values=[1.0]), "values"),
])
def test_bad_arguments_raise_value_error_naming_them(kwargs, name):
    axes = kwargs.pop("axes", "dead-band")
    with pytest.raises(ValueError, match=name):
        tw.sweep_paper(axes, frame=False, **kwargs)
    with pytest.raises(ValueError, match=name):
        native.paper_sweep(axes, **kwargs)


def test_sweep_axes_refuses_bad_span_and_steps():
    with pytest.raises(ValueError, match="span"):
        tw.sensitivity.axes(span=1.0)
    with pytest.raises(ValueError, match="steps"):
        tw.sensitivity.axes(steps=0)


def test_sweep_figure_has_one_panel_per_axis_and_the_paper_lines(rows):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from pytwinworm import plot

    fig = plot.sweep_figure(rows)
    assert isinstance(fig, Figure) and len(fig.axes) == len(TINY_AXES)
    for ax, axis in zip(fig.axes, TINY_AXES):
        mine = [r for r in rows if r["axis"] == axis]
        dashed = sorted(line.get_ydata()[0] for line in ax.get_lines()
                        if line.get_linestyle() == "--")
        assert dashed == [-17.0, -13.3]
        # PDF's seed-mean averages are drawn against the values, fuzzy2's beside them.
        labels = [line.get_label() for line in ax.get_lines()]
        assert any(x.startswith("fuzzy2") for x in labels)
        drawn = [line for line in ax.get_lines() if line.get_label() == "PDF, random"]
        if not drawn:  # errorbar containers hold their line under the container's label
            drawn = [c.lines[0] for c in ax.containers if c.get_label() == "PDF, random"]
        assert list(drawn[0].get_xdata()) == sorted(r["value"] for r in mine)
        assert list(drawn[0].get_ydata()) == [r["pdf_rnd_mean"] for r in
                                              sorted(mine, key=lambda r: r["value"])]
    matplotlib.pyplot.close(fig)
    with pytest.raises(ValueError, match="rows"):
        plot.sweep_figure([])


def test_findings_follow_the_rows(rows):
    from pytwinworm.report import sweep_findings, sweep_markdown

    text = sweep_findings(rows)
    n = len(rows)
    assert f"Over the {n} swept values" in text
    worst = min(r[f"pdf_{c}_mean"] for r in rows for c in ("dec", "rnd"))
    assert f"{worst:.1f}" in text
    best = min(rows, key=lambda r: r["rms_distance"])
    assert f"rms distance {best['rms_distance']:.2f}" in text
    # Rows moved into the paper's range are reported as such: the findings are computed.
    moved = [dict(r) for r in rows]
    for r in moved[:2]:
        r["pdf_dec_mean"], r["pdf_rnd_mean"], r["pdf_in_range_mean"] = -13.0, -16.0, 2
    shifted = sweep_findings(moved)
    assert f"at 2 of {n} values" in shifted and "-16.0" in shifted
    table = sweep_markdown(rows)
    lines = table.strip().splitlines()
    assert lines[0].startswith("| axis | value | PDF pole |")
    assert lines[2].startswith("| paper |") and "-13.3 / 9.22" in lines[2]
    assert len(lines) == 3 + n
