"""Design sweeps: ``tw.grid`` and ``tw.sweep``, bit-identical serially, on threads, on
processes and on a Dask LocalCluster; the design reaches the table; the heat map."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing

import numpy as np
import pandas as pd
import pytest

import pytwinworm as tw

#: A small sweep (4 designs of the reduced Table 1 with the true model: a second or so).
AXES = {"fuzzy2.gain_step": [0.02, 0.06], "pdf.pole": [40.0, 80.0]}
OPTIONS = {"targets_per_class": 1, "repeats": 1, "design": "true", "progress": False}


@pytest.fixture(scope="module")
def serial() -> pd.DataFrame:
    return tw.sweep(tw.grid(AXES), **OPTIONS)


def assert_bit_identical(a: pd.DataFrame, b: pd.DataFrame) -> None:
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    for column in a.columns:
        if a[column].dtype.kind == "f":
            np.testing.assert_array_equal(a[column].to_numpy().view(np.uint64),
                                          b[column].to_numpy().view(np.uint64), err_msg=column)


def test_grid_is_the_cartesian_product_first_key_slowest():
    g = tw.grid({"a.x": [1, 2], "b.y": [3, 4, 5]})
    assert len(g) == 6
    assert g[0] == {"a.x": 1, "b.y": 3} and g[1] == {"a.x": 1, "b.y": 4}
    assert g[-1] == {"a.x": 2, "b.y": 5}


def test_the_frame_is_tidy_and_the_design_reaches_the_table(serial):
    assert len(serial) == 4 * 3 * 4  # designs x classes x controllers
    assert list(serial.columns[:5]) == ["fuzzy2.gain_step", "pdf.pole", "design", "class",
                                        "controller"]
    assert serial.groupby("design").size().tolist() == [12] * 4
    # PDF's pole is the design's (held, not tuned).
    assert (serial["pdf_pole"] == serial["pdf.pole"]).all()
    # One design's rows are run_table's with those controllers, the pole held.
    direct = tw.run_table(targets_per_class=1, repeats=1, design="true",
                          controllers={"fuzzy2": tw.Fuzzy2(gain_step=0.06),
                                       "pdf": tw.PDF(pole=40.0)}, keep=["pdf.pole"])
    rows = serial[serial["design"] == 2]
    assert rows["fuzzy2.gain_step"].eq(0.06).all() and rows["pdf.pole"].eq(40.0).all()
    for r in rows.to_dict("records"):
        expect = direct.get(r["class"], r["controller"])
        assert {k: r[k] for k in tw.experiment.STATS if k != "mean_settling"} == \
            {k: expect[k] for k in tw.experiment.STATS if k != "mean_settling"}
    # The pole changes PDF's moves, the gain step fuzzy2's.
    pdf = serial[serial["controller"] == "pdf"].groupby("pdf.pole")["mean_settling"].mean()
    assert pdf[40.0] != pdf[80.0]
    fz = serial[serial["controller"] == "fuzzy2"].groupby("fuzzy2.gain_step")["mean_settling"]
    assert fz.mean()[0.02] != fz.mean()[0.06]


def test_threads_and_processes_give_bit_identical_frames(serial):
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        assert_bit_identical(serial, tw.sweep(tw.grid(AXES), executor=pool, **OPTIONS))
    # A fresh interpreter per worker: a forked child would inherit the parent's Rayon pool
    # without its threads.
    spawn = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=spawn) as pool:
        assert_bit_identical(serial, tw.sweep(tw.grid(AXES), executor=pool, **OPTIONS))


def test_a_dask_local_cluster_gives_the_bit_identical_frame(serial):
    distributed = pytest.importorskip("distributed", reason="installed by requirements.txt")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        assert_bit_identical(serial, tw.sweep(tw.grid(AXES), executor=client, **OPTIONS))


def test_progress_plant_keys_and_errors():
    calls = []
    frame = tw.sweep([{}, {"plant.inertia": 1.8}], progress=lambda d, n: calls.append((d, n)),
                     targets_per_class=1, repeats=1, design="true")
    assert calls == [(1, 2), (2, 2)]
    assert frame["plant.inertia"].isna().sum() == 12 and (frame["plant.inertia"] == 1.8).sum() == 12
    base, heavy = (frame[frame["design"] == i] for i in (0, 1))
    assert base["mean_settling"].tolist() != heavy["mean_settling"].tolist()
    with pytest.raises(ValueError, match=r"designs\[1\].*'fuzzy3.gain_step'"):
        tw.sweep([{}, {"fuzzy3.gain_step": 0.1}], progress=False)
    with pytest.raises(ValueError, match=r"designs\[0\]: fuzzy2"):
        tw.sweep([{"fuzzy2.gain_stride": 0.1}], progress=False)
    with pytest.raises(ValueError, match=r"designs\[0\]: plant"):
        tw.sweep([{"plant.inertia": -1.0}], progress=False)
    with pytest.raises(TypeError, match="table options"):
        tw.sweep([{}], progress=False, repeat=3)
    with pytest.raises(ValueError, match="executor"):
        tw.sweep([{}], executor=5, progress=False)
    with pytest.raises(ValueError, match=r"keep\[1\].*fuzzy2.nothing"):
        tw.run_table(targets_per_class=1, repeats=1, keep=["pdf.pole", "fuzzy2.nothing"])


def test_a_grid_past_the_design_cap_is_refused_before_it_is_built():
    # 1000 x 1000 values made a million designs; the command line's cap applies here too.
    low, high, _ = tw.parameter_limits()["designs"]
    assert (low, high) == (1, 10_000)
    with pytest.raises(ValueError, match=r"`designs` = 1000000 is out of range \(valid: 1 to "
                                         r"10000\): the grid of 1000 pdf.pole x 1000 pd.zeta"):
        tw.grid({"pdf.pole": [50.0] * 1000, "pd.zeta": [1.0] * 1000})
    assert len(tw.grid({"pdf.pole": [50.0] * high})) == high
    with pytest.raises(ValueError, match="`designs` = 10001"):
        tw.sweep([{}] * (high + 1), progress=False)


def test_a_held_error_scale_survives_the_design_a_free_one_does_not():
    # The design step sets fuzzy2's error scale from the design model's friction; a design
    # that sets it keeps it (the frame shows different results), one that does not, not.
    frame = tw.sweep([{}, {"fuzzy2.error_scale_counts": 5.0}], progress=False,
                     targets_per_class=2, repeats=1, design="true")
    fz = frame[frame["controller"] == "fuzzy2"]
    base, held = (fz[fz["design"] == i]["mean_settling"].tolist() for i in (0, 1))
    assert base != held
    direct = tw.run_table(targets_per_class=2, repeats=1, design="true",
                          controllers={"fuzzy2": tw.Fuzzy2(error_scale_counts=5.0)})
    # Without keep the design overwrites the scale: the default table.
    assert [direct.get(c, "fuzzy2")["mean_settling"] for c in tw.experiment.CLASSES] == base


def test_heat_map_of_a_metric_over_two_axes(serial):
    import matplotlib

    matplotlib.use("Agg")
    from pytwinworm.plot import sweep_heatmap

    ax = sweep_heatmap(serial, "fuzzy2.gain_step", "pdf.pole", "mean_settling",
                       controller="pdf", position_class="random")
    image = ax.images[0].get_array()
    rows = serial[(serial["controller"] == "pdf") & (serial["class"] == "random")]
    expected = rows.pivot_table(index="pdf.pole", columns="fuzzy2.gain_step",
                                values="mean_settling").to_numpy()
    np.testing.assert_array_equal(np.asarray(image), expected)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0.02", "0.06"]
    with pytest.raises(ValueError, match="column"):
        sweep_heatmap(serial, "fuzzy2.gain_step", "pd.omega_n")


def test_the_cli_design_sweep_gives_the_same_numbers(serial, tmp_path):
    import _cli

    path = tmp_path / "designs.csv"
    _cli.run("sweep", "--quiet", "--true-model", "--targets", "1", "--repeats", "1",
             "--design", "fuzzy2.gain_step=0.02,0.06", "--design", "pdf.pole=40,80",
             "--csv", str(path))
    # pandas' default float parser may miss the nearest double by an ulp; the CLI writes
    # shortest round-trip decimals, so read them back exactly.
    cli = pd.read_csv(path, float_precision="round_trip")
    assert list(cli.columns) == list(serial.columns)
    for column in serial.columns:
        ours, theirs = serial[column].to_numpy(), cli[column].to_numpy()
        if serial[column].dtype.kind == "f":
            np.testing.assert_array_equal(ours.astype(float).view(np.uint64),
                                          theirs.astype(float).view(np.uint64), err_msg=column)
        else:
            assert ours.tolist() == theirs.tolist(), column
