"""read_mcap and the mcap= logs of simulate/run_table; identification and the model file."""

from __future__ import annotations

import numpy as np
import pytest

import pytwinworm as tw


def test_simulate_log_reads_back_as_the_trace(tmp_path):
    path = tmp_path / "move.mcap"
    t = tw.simulate(tw.Plant(), tw.Fuzzy2(), 1.0, 1.5, 3, mcap=path)
    log = tw.read_mcap(path)
    assert log.truncated is None
    assert {c[0] for c in log.channels} == {"/twinworm/config", "/twinworm/sample",
                                            "/twinworm/move", "/twinworm/log"}
    s = log.samples
    assert len(s["tick"]) == len(t) == 1500
    for col in ("counts", "error_counts", "torque", "kp", "kd", "delta_kp", "velocity"):
        assert np.array_equal(s[col], getattr(t, col)), col
    assert np.array_equal(s["tick"], np.arange(1500))
    assert np.allclose(s["time"], t.time, atol=1e-12)
    assert log.moves[0]["final_error"] == t.final_error
    assert log.moves[0]["controller"] == "fuzzy2" and log.moves[0]["seed"] == 3
    assert log.config["kind"] == "simulate" and log.config["seed"] == 3
    assert set(np.unique(s["worm"])) <= {"A", "B", ""}
    assert "1500 samples" in repr(log)
    pd = pytest.importorskip("pandas")
    assert isinstance(log.to_pandas(), pd.DataFrame) and len(log.moves_to_pandas()) == 1


def test_table_log_has_every_move(tmp_path):
    path = tmp_path / "table.mcap"
    table = tw.run_table(targets_per_class=1, repeats=2, mcap=path)
    log = tw.read_mcap(path)
    assert len(log.moves) == 3 * 2 * 4
    assert len(log.samples["tick"]) == 24 * 1500
    pdf = [m for m in log.moves if m["controller"] == "pdf"]
    errors = [m["final_error"] for m in pdf if m["class"] == "random"]
    assert np.mean(errors) == pytest.approx(table.get("random", "pdf")["mean"])
    assert np.array_equal(log.move(5)["tick"], np.arange(1500))


def test_a_truncated_log_still_reads(tmp_path):
    path = tmp_path / "t.mcap"
    tw.run_table(targets_per_class=1, repeats=1, mcap=path)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    log = tw.read_mcap(cut)
    assert log.truncated is not None and 0 < len(log.moves) < 12


def test_not_an_mcap_file(tmp_path):
    path = tmp_path / "x.mcap"
    path.write_bytes(b"hello")
    with pytest.raises(ValueError, match="not an MCAP file"):
        tw.read_mcap(path)


def test_model_file_round_trip(tmp_path):
    plant = tw.Plant(inertia=1.8)
    model = tw.Model.of_plant(plant)
    assert model.inertia == 1.8 and model.teeth == 90
    path = tmp_path / "model.toml"
    model.save(path)
    assert tw.Model.load(path) == model
    back = model.to_plant(tw.Plant())
    assert back.inertia == 1.8 and back.preload_drag == 0.0
    # The profiles carry the preload: friction is the same everywhere.
    theta = np.linspace(0, 6.28, 1000)
    assert np.allclose(back.static_friction(theta), plant.static_friction(theta), atol=1e-12)
    with pytest.raises(ValueError, match="inertia"):
        tw.Model.from_toml(model.to_toml().replace("inertia = 1.8", "inertia = -1.0"))


def test_identification_finds_the_plant(tmp_path):
    plant = tw.Plant()
    path = tmp_path / "id.mcap"
    found = tw.identify(plant, seed=2, mcap=path)
    assert found.model.inertia == pytest.approx(plant.inertia, rel=0.02)
    assert found.inertia["pairs"] >= 2
    theta = np.linspace(0, 2 * np.pi, 2000)
    fitted = found.model.to_plant(plant)
    err = np.abs(fitted.static_friction(theta) - plant.static_friction(theta))
    assert err.max() < 0.05 * plant.static_friction(theta).mean()
    assert found.model.report is not None
    # The log replays to the same model.
    again = tw.identify_mcap(path)
    assert again.model == found.model
    log = tw.read_mcap(path)
    assert log.other, "the identification log has its own channels"


def test_a_designed_table_log_repeats_the_table(tmp_path):
    """With a design model the logged moves use the controllers the table used."""
    path = tmp_path / "designed.mcap"
    design = tw.Model.of_plant(tw.Plant(inertia=1.7))
    table = tw.run_table(targets_per_class=1, repeats=2, design=design, mcap=path)
    log = tw.read_mcap(path)
    for cls in ("friction-increase", "friction-decrease", "random"):
        for ctrl in ("pd", "fuzzy1", "fuzzy2", "pdf"):
            errors = [m["final_error"] for m in log.moves
                      if m["class"] == cls and m["controller"] == ctrl]
            assert np.mean(errors) == pytest.approx(table.get(cls, ctrl)["mean"]), (cls, ctrl)
