"""simulate(): the Rust trajectory bit for bit, the trace's contents, plant overrides."""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

import pytwinworm as tw
from pytwinworm import _testing

CONTROLLERS = {"pd": tw.PD, "fuzzy1": tw.Fuzzy1, "fuzzy2": tw.Fuzzy2, "pdf": tw.PDF}
COLUMNS = ("counts", "torque", "error", "velocity", "kp", "kd", "delta_kp", "p", "d", "i")


@pytest.mark.parametrize("kind", list(CONTROLLERS))
@pytest.mark.parametrize("target, seed", [(1.0, 1), (math.radians(90.0), 7), (4.2, 123)])
def test_simulate_equals_the_rust_experiment_move_bit_for_bit(kind, target, seed):
    ref = _testing.reference_run_move(kind, target, math.pi / 180, 1.5, seed)
    t = tw.simulate(tw.Plant(), CONTROLLERS[kind](), target, 1.5, seed)
    for col in COLUMNS:
        a, b = np.asarray(getattr(t, col)), ref[col]
        assert a.dtype == b.dtype and np.array_equal(a.view(np.uint64) if a.dtype == np.float64
                                                     else a, b.view(np.uint64)
                                                     if b.dtype == np.float64 else b), col
    assert t.final_error == ref["final_error"]
    assert t.final_kp == ref["final_kp"]
    assert t.summary["target_counts"] == ref["target_counts"]
    assert t.summary["overshoot"] == ref["overshoot"]
    assert t.limit_cycle == ref["limit_cycle"]


@pytest.mark.parametrize("model", ["stribeck", "lugre"])
def test_other_friction_models_equal_the_rust_experiment(model):
    ref = _testing.reference_run_move("fuzzy2", 2.0, math.pi / 180, 0.6, 3, friction=model)
    t = tw.simulate(tw.Plant(model=model), tw.Fuzzy2(), 2.0, 0.6, 3)
    assert np.array_equal(t.counts, ref["counts"])
    assert np.array_equal(t.torque.view(np.uint64), ref["torque"].view(np.uint64))


def test_trace_contents():
    plant = tw.Plant()
    t = tw.simulate(plant, tw.Fuzzy2(), 1.0, duration=1.5, seed=1)
    n = 1500
    assert len(t) == n
    for name in ("time", "position", "omega", "counts", "error_counts", "error", "velocity",
                 "torque", "torque_applied", "kp", "kd", "delta_kp", "saturated", "faulted",
                 "static_friction"):
        assert getattr(t, name).shape == (n,), name
    assert t.time[0] == 0.0 and t.time[1] == pytest.approx(1e-3)
    q = plant.rad_per_count
    # The encoder floors the true angle.
    assert np.all(t.counts == np.floor(t.position / q))
    assert np.array_equal(t.error_counts, t.summary["target_counts"] - t.counts)
    assert t.counts[0] == math.floor(t.summary["target_counts"] - math.radians(1.0) / q)
    # Kp starts at Kp0, never decreases within a move, and δKp is its increment.
    kp0 = tw.Fuzzy2().kp0
    assert t.kp[0] >= kp0 and np.all(np.diff(t.kp) >= 0)
    assert np.allclose(np.diff(t.kp), t.delta_kp[1:], rtol=1e-12, atol=1e-9)
    assert t.kp.max() <= 40 * kp0 * (1 + 1e-12)
    # DAC quantisation: the applied torque is a multiple of one code step.
    step = 18 * 20 / 4096
    codes = t.torque_applied / step
    assert np.allclose(codes - np.round(codes * 2) / 2, 0, atol=1e-6)
    assert abs(t.final_error) <= 1 and t.summary["fault"] is None
    assert 0.9 < t.summary["variation"] < 1.1
    assert "fuzzy2" in repr(t)


def test_pd_stops_short_and_fuzzy_reaches_the_target():
    plant = tw.Plant()
    pd = tw.simulate(plant, tw.PD(), 1.0, 1.5, 1)
    fz = tw.simulate(plant, tw.Fuzzy2(), 1.0, 1.5, 1)
    assert 5 <= pd.final_error <= 30
    assert abs(fz.final_error) <= 1
    assert fz.final_kp > 2 * pd.final_kp


def test_plant_overrides_change_the_physics():
    free = tw.Plant(model="frictionless")
    t = tw.simulate(free, tw.PD(), 1.0, 1.5, 1)
    assert abs(t.final_error) <= 1  # nothing to stop it
    heavy = tw.simulate(tw.Plant(preload_drag=3.0), tw.PD(), 1.0, 1.5, 1)
    light = tw.simulate(tw.Plant(preload_drag=0.0), tw.PD(), 1.0, 1.5, 1)
    assert heavy.final_error > light.final_error
    assert tw.Plant(inertia=2.0).inertia == 2.0


def test_start_and_step_place_the_move():
    t = tw.simulate(tw.Plant(), tw.PD(), 1.0, 0.1, 1, start=0.99)
    assert t.position[0] == 0.99
    t = tw.simulate(tw.Plant(), tw.PD(), 1.0, 0.1, 1, step=math.radians(2.0))
    q = tw.Plant().rad_per_count
    assert t.position[0] == t.summary["target_counts"] * q - math.radians(2.0)
    # The encoder floors: 2° is 1111.1 counts, read as 1112 counts short.
    assert t.error_counts[0] == 1112


def test_custom_rules_drive_the_fuzzy_controller(paper2):
    built = tw.fuzzy.Mamdani(paper2.inputs, paper2.output, paper2.rules)
    a = tw.simulate(tw.Plant(), tw.Fuzzy2(), 1.0, 1.5, 1)
    b = tw.simulate(tw.Plant(), tw.Fuzzy2(rules=built), 1.0, 1.5, 1)
    assert np.array_equal(a.kp, b.kp)  # same rules, other engine: same bits
    gentle = tw.fuzzy.Mamdani(
        inputs=[("e", (0.0, 1.0), {"any": (0, 0, 1, 1)}), ("v", (-1.0, 1.0), {"any": (-1, -1, 1, 1)})],
        output=("dkp", (0.0, 1.0), {"tiny": (0, 0, 0.02)}),
        rules=[(("any", "any"), "tiny")])
    c = tw.simulate(tw.Plant(), tw.Fuzzy2(rules=gentle), 1.0, 1.5, 1)
    assert c.final_kp < a.final_kp
    one = tw.simulate(tw.Plant(), tw.Fuzzy1(rules=tw.fuzzy.paper_one_input()), 1.0, 1.5, 1)
    assert np.array_equal(one.kp, tw.simulate(tw.Plant(), tw.Fuzzy1(), 1.0, 1.5, 1).kp)


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    t = tw.simulate(tw.Plant(), tw.PDF(), 1.0, 0.2, 1)
    frame = t.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert frame.index.name == "time" and len(frame) == 200
    assert {"position", "counts", "error", "velocity", "torque", "kp", "kd",
            "delta_kp"} <= set(frame.columns)
    assert frame.attrs["final_error"] == t.final_error
    assert frame.attrs["controller"] == "pdf"


def test_long_calls_release_the_gil(paper2):
    """A Python thread keeps counting while the Rust code runs: the GIL is released."""
    counter = [0]
    stop = threading.Event()

    def count() -> None:
        while not stop.is_set():
            counter[0] += 1

    x = np.random.default_rng(0).uniform(0, 1, 3_000_000)
    thread = threading.Thread(target=count)
    thread.start()
    try:
        time.sleep(0.05)
        for call in (lambda: paper2.evaluate_many(x, x - 0.5),
                     lambda: tw.simulate(tw.Plant(), tw.Fuzzy2(), 1.0, 60.0, 1),
                     lambda: tw.run_table(targets_per_class=3, repeats=3)):
            before = counter[0]
            call()
            assert counter[0] - before > 100, "the counting thread did not run"
    finally:
        stop.set()
        thread.join()


def test_recording_hardware_refuses_a_non_finite_torque():
    # The `Hardware` contract: a non-finite command is refused with InvalidCommand and the
    # plant does not move (the recorder notes nothing; the runner's zero is the tick's write).
    for bad in (float("nan"), float("inf"), -float("inf")):
        refused, recorded = tw._pytwinworm._write_torque_probe(bad)
        assert refused == "torque command is not finite"
        assert recorded == 0
    assert tw._pytwinworm._write_torque_probe(1.0) == (None, 1)
