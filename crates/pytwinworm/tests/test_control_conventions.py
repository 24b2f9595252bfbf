"""python-control conventions: ``t, y = trace``, ``step_info`` checked against python-control's
own ``step_info`` and a closed form, ``Model.to_control`` against ``1/(J s²)``, ``plot()``
returning axes, and the Jupyter representations."""

from __future__ import annotations

import math

import control
import matplotlib
import numpy as np
import pytest

import pytwinworm as tw

matplotlib.use("Agg")

KEYS = ("RiseTime", "SettlingTime", "SettlingMin", "SettlingMax", "Overshoot", "Undershoot",
        "Peak", "PeakTime", "SteadyStateValue")


@pytest.fixture(scope="module")
def traces() -> list:
    plant = tw.Plant()
    return [tw.simulate(plant, c, target, 1.5, seed)
            for c, target, seed in ((tw.PD(), 0.7, 1), (tw.Fuzzy2(), 1.3, 2),
                                    (tw.PDF(pole=80.0), 2.0, 3), (tw.Fuzzy1(), -0.4, 4))]


def test_a_trace_unpacks_as_t_y_and_keeps_its_named_arrays(traces):
    trace = traces[1]
    t, y = trace
    assert t is trace.time and len(y) == len(trace)
    np.testing.assert_array_equal(y, trace.counts - trace.counts[0])
    # The move is a step of 1° in counts from where it started.
    step = round(math.radians(1.0) / trace.plant.rad_per_count)
    assert abs(y[-1] - step) <= 2
    np.testing.assert_array_equal(trace.inputs, trace.torque_applied)
    assert trace.kp.shape == trace.time.shape and trace.final_error == trace.summary["final_error"]


def test_step_info_equals_python_control_on_the_same_arrays(traces):
    for trace in traces:
        t, y = trace
        ours = trace.step_info()
        theirs = control.step_info(y, T=t)
        assert set(ours) == set(KEYS) == set(theirs)
        for k in KEYS:
            assert ours[k] == pytest.approx(theirs[k], rel=1e-12, abs=1e-12, nan_ok=True), k
        # With a given final value (the target step) and other thresholds, too.
        final = float(trace.summary["target_counts"] - trace.counts[0])
        ours = trace.step_info(final_output=final, SettlingTimeThreshold=0.05,
                               RiseTimeLimits=(0.05, 0.95))
        theirs = control.step_info(y, T=t, yfinal=final, SettlingTimeThreshold=0.05,
                                   RiseTimeLimits=(0.05, 0.95))
        for k in KEYS:
            assert ours[k] == pytest.approx(theirs[k], rel=1e-12, abs=1e-12, nan_ok=True), k


def test_step_info_of_a_second_order_step_is_the_closed_form():
    # y = 1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t): overshoot e^{−πζ/√(1−ζ²)}, peak at
    # π/ω_d, 2 % settling near 4/(ζω) for small ζ (checked loosely), final value 1.
    zeta, w = 0.3, 10.0
    wd = w * math.sqrt(1 - zeta ** 2)
    t = np.linspace(0.0, 20.0, 2_000_001)
    y = 1 - np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2)
                                     * np.sin(wd * t))
    info = tw.step_info(t, y, final_output=1.0)
    assert info["Overshoot"] == pytest.approx(100 * math.exp(-math.pi * zeta
                                                             / math.sqrt(1 - zeta ** 2)), rel=1e-6)
    assert info["PeakTime"] == pytest.approx(math.pi / wd, abs=2e-5)
    assert info["Peak"] == pytest.approx(1 + math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)),
                                         rel=1e-9)
    assert info["SteadyStateValue"] == 1.0 and info["Undershoot"] == 0.0
    assert 0.8 * 4 / (zeta * w) < info["SettlingTime"] < 1.2 * 4 / (zeta * w)
    # Rise 10 %→90 % by bisection on the closed form.
    def first(level: float) -> float:
        lo, hi = 0.0, math.pi / wd
        for _ in range(80):
            mid = (lo + hi) / 2
            v = 1 - math.exp(-zeta * w * mid) * (math.cos(wd * mid) + zeta
                                                  / math.sqrt(1 - zeta ** 2) * math.sin(wd * mid))
            lo, hi = (mid, hi) if v < level else (lo, mid)
        return hi
    assert info["RiseTime"] == pytest.approx(first(0.9) - first(0.1), abs=2e-5)


def test_step_info_of_a_wheel_that_never_moved_is_nan_not_an_error():
    info = tw.step_info([0.0, 0.001, 0.002], [0.0, 0.0, 0.0])
    assert math.isnan(info["RiseTime"]) and math.isnan(info["SettlingTime"])
    assert info["Peak"] == 0.0 and info["SteadyStateValue"] == 0.0
    with pytest.raises(ValueError, match="time, y"):
        tw.step_info([0.0, 1.0], [0.0])


def test_model_to_control_is_the_rigid_wheel():
    model = tw.Model.of_plant(tw.Plant())
    j = model.inertia
    sys = model.to_control()
    assert isinstance(sys, control.TransferFunction)
    assert sys.input_labels == ["torque"] and sys.output_labels == ["position"]
    np.testing.assert_allclose(sys.poles(), [0.0, 0.0], atol=1e-9)
    for w in (1.0, 37.0, 900.0):
        assert complex(control.evalfr(sys, 1j * w)) == pytest.approx(-1.0 / (j * w * w), rel=1e-12)
    counts = model.to_control(counts_per_rev=200_000)
    assert complex(control.evalfr(counts, 2j)) == pytest.approx(
        -200_000 / (2 * math.pi) / (4 * j), rel=1e-12)
    # Zero-order hold of 1/(J s²) at period T: T²/(2J)·(z + 1)/(z − 1)².
    dt = 1e-3
    discrete = model.to_control(dt=dt)
    assert discrete.dt == dt
    for z in (0.5 + 0.5j, -0.3j, 2.0):
        expected = dt * dt / (2 * j) * (z + 1) / (z - 1) ** 2
        assert complex(control.evalfr(discrete, z)) == pytest.approx(expected, rel=1e-9)


def test_plot_methods_return_axes_and_accept_them(traces):
    import matplotlib.pyplot as plt

    axes = traces[0].plot()
    assert len(axes) == 2 and all(isinstance(a, matplotlib.axes.Axes) for a in axes)
    assert len(axes[0].lines) >= 1
    fig, given = plt.subplots(2, 1)
    assert traces[1].plot(ax=given) == list(given)
    assert given[0].lines
    table = tw.run_table(targets_per_class=1, repeats=1, design="true")
    bars = table.plot()
    assert len(bars) == 2 and bars[0].patches
    plt.close("all")


def test_jupyter_representations(traces):
    table = tw.run_table(targets_per_class=1, repeats=1, design="true")
    html = table._repr_html_()
    assert html.startswith("<table>") and html.count("<tr>") == 1 + len(table.rows)
    assert "friction-increase" in html and "fuzzy2" in html
    assert table._repr_markdown_() == table.to_markdown()
    trace = traces[2]
    md = trace._repr_markdown_()
    assert f"{trace.summary['final_error']} counts" in md and "| controller | pdf |" in md
    assert "<table>" in trace._repr_html_() and "final error" in trace._repr_html_()
    tables = tw.Tables({"rigid": table})
    assert tables._repr_html_().count("<table>") == 1 and "**rigid**" in tables._repr_markdown_()
