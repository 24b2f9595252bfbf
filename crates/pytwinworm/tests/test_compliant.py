"""The compliant drive from Python: ``Plant(compliant=True, ...)``, its traces, its table."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import pytwinworm as tw
from pytwinworm import _testing
from pytwinworm.sim import COLUMNS, COMPLIANT_COLUMNS

CONTROLLERS = {"pd": tw.PD, "fuzzy1": tw.Fuzzy1, "fuzzy2": tw.Fuzzy2, "pdf": tw.PDF}

#: The fields of `twinworm_plant::compliant::Drive`, in declaration order.
DRIVE_KEYWORDS = [
    "rotor_inertia", "worm_inertia", "shaft_stiffness", "mesh_stiffness", "damping_ratio",
    "dead_band", "rotor_friction", "wheel_friction", "amplifier_offset", "cogging_amplitude",
    "cogging_periods", "motor_counts_per_rev",
]


def bits(a: np.ndarray) -> np.ndarray:
    return a.view(np.uint64) if a.dtype == np.float64 else a


def test_drive_keywords_come_from_the_serde_form_of_drive():
    assert [k for k, _ in tw.Plant.DRIVE_PARAMETERS] == list(tw.Plant.DRIVE_PATHS)
    assert list(tw.Plant.DRIVE_PATHS) == DRIVE_KEYWORDS
    assert all(p == "drive." + k for k, p in tw.Plant.DRIVE_PATHS.items())
    assert all(what for _, what in tw.Plant.DRIVE_PARAMETERS)
    # No drive keyword shadows a rigid one.
    assert not set(tw.Plant.DRIVE_PATHS) & set(tw.Plant.PATHS)


def test_the_stub_declares_every_drive_keyword():
    import pathlib

    stub = (pathlib.Path(tw.__file__).parent / "_pytwinworm.pyi").read_text(encoding="utf-8")
    for name in DRIVE_KEYWORDS + ["DRIVE_PARAMETERS", "DRIVE_PATHS", "compliant"]:
        assert f"    {name}: " in stub, name


def test_compliant_plant_defaults_and_keywords():
    p = tw.Plant(compliant=True)
    assert p.compliant and not tw.Plant().compliant
    assert p.rotor_inertia == 0.8 and p.worm_inertia == 0.5 and p.mesh_stiffness == 1e6
    assert p.dead_band == pytest.approx(3 * p.rad_per_count, rel=1e-15)
    assert p.cogging_periods == 24 and isinstance(p.cogging_periods, int)
    assert p.inertia == tw.Plant().inertia and p.model == "karnopp"
    assert repr(p) == "Plant(compliant=True)"
    q = tw.Plant(compliant=True, mesh_stiffness=1.2e6, dead_band=0.0, inertia=2.0)
    assert repr(q) == "Plant(compliant=True, inertia=2.0, mesh_stiffness=1200000.0, dead_band=0.0)"
    assert q.replace(mesh_stiffness=2e6).mesh_stiffness == 2e6
    assert q.replace(compliant=False) == tw.Plant(inertia=2.0)
    assert q.replace(compliant=True) == q  # keeps its drive
    assert tw.Plant().replace(compliant=True) == p
    assert q != tw.Plant(inertia=2.0) and p != tw.Plant()


def test_compliant_plant_params_round_trip_and_pickle():
    p = tw.Plant(compliant=True, mesh_stiffness=1.2e6, cogging_amplitude=0.2,
                 cogging_periods=36, amplifier_offset=-0.1, preload_drag=0.3)
    d = p.params()
    assert d["compliant"] is True and d["mesh_stiffness"] == 1.2e6
    assert set(DRIVE_KEYWORDS) <= set(d) and set(tw.Plant.PATHS) <= set(d)
    assert tw.Plant(**d) == p
    # The rigid plant's params() are as before: no drive, no `compliant` key.
    assert "compliant" not in tw.Plant().params()
    assert not set(DRIVE_KEYWORDS) & set(tw.Plant().params())
    for protocol in range(2, pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(p, protocol=protocol))
        assert back == p and back.compliant and back.params() == d


@pytest.mark.parametrize("kw, match", [
    ({"mesh_stiffness": 1e6}, "mesh_stiffness: a parameter of the compliant drive"),
    ({"compliant": True, "mesh_stiffness": -1.0}, "mesh_stiffness must be positive"),
    ({"compliant": True, "mesh_stiffness": math.nan}, "mesh_stiffness"),
    ({"compliant": True, "worm_inertia": 1.0}, "worm_inertia"),
    ({"compliant": True, "damping_ratio": 3.0}, "damping_ratio"),
    ({"compliant": True, "cogging_periods": 0}, "cogging_periods"),
    ({"compliant": True, "cogging_periods": 70000}, "cogging_periods"),
    ({"compliant": True, "motor_counts_per_rev": 2**23 + 1}, "motor_counts_per_rev"),
    ({"compliant": True, "motor_counts_per_rev": -1}, "motor_counts_per_rev"),
    ({"compliant": True, "shaft_stiffness": 1e15}, "shaft_stiffness"),
    ({"compliant": True, "model": "lugre"}, "Karnopp contacts only"),
    ({"compliant": 1}, "compliant: expected True or False"),
])
def test_bad_drive_values_name_their_keyword(kw, match):
    with pytest.raises(ValueError, match=match):
        tw.Plant(**kw)


def test_drive_attributes_of_a_rigid_plant():
    with pytest.raises(AttributeError, match="compliant drive"):
        tw.Plant().mesh_stiffness
    with pytest.raises(TypeError, match="unexpected keyword"):
        tw.Plant(compliant=True, mesh_stiffnes=1e6)


@pytest.mark.parametrize("kind", list(CONTROLLERS))
@pytest.mark.parametrize("plant, target, seed", [
    (tw.Plant(compliant=True), 1.0, 1),
    (tw.Plant(compliant=True, mesh_stiffness=1.2e6, dead_band=1e-4, cogging_amplitude=0.3,
              amplifier_offset=0.2), 4.2, 7),
])
def test_simulate_equals_the_rust_compliant_move_bit_for_bit(kind, plant, target, seed):
    ref = _testing.reference_run_move(kind, target, math.pi / 180, 0.6, seed, plant=plant)
    t = tw.simulate(plant, CONTROLLERS[kind](), target, 0.6, seed)
    for col in ("counts", "torque", "error", "velocity", "kp", "kd", "delta_kp", "p", "d",
                "i"):
        a, b = np.asarray(getattr(t, col)), ref[col]
        assert a.dtype == b.dtype and np.array_equal(bits(a), bits(b)), col
    assert t.final_error == ref["final_error"] and t.final_kp == ref["final_kp"]
    assert t.summary["target_counts"] == ref["target_counts"]
    assert t.summary["overshoot"] == ref["overshoot"]
    assert t.limit_cycle == ref["limit_cycle"]


def test_the_reference_itself_tells_the_plants_apart():
    rigid = _testing.reference_run_move("pd", 1.0, math.pi / 180, 0.3, 1)
    compliant = _testing.reference_run_move("pd", 1.0, math.pi / 180, 0.3, 1,
                                          plant=tw.Plant(compliant=True))
    assert not np.array_equal(rigid["torque"], compliant["torque"])
    assert np.array_equal(rigid["counts"],
                          _testing.reference_run_move("pd", 1.0, math.pi / 180, 0.3, 1,
                                                    plant=tw.Plant())["counts"])


def test_compliant_trace_columns():
    plant = tw.Plant(compliant=True)
    t = tw.simulate(plant, tw.PD(), 1.0, 0.5, 2)
    n = len(t)
    assert n == 500 and t.compliant
    for name in COLUMNS + COMPLIANT_COLUMNS:
        assert getattr(t, name).shape == (n,), name
    assert list(t.columns()) == list(COLUMNS + COMPLIANT_COLUMNS)
    q = plant.rad_per_count
    # At rest at the start: bodies together, springs relaxed.
    assert t.rotor_angle[0] == t.worm_angle[0] == t.position[0]
    assert t.shaft_torque[0] == 0.0 and t.mesh_torque[0] == 0.0
    # The encoder reads the wheel; the rotor leads it while driving forwards.
    assert np.all(t.counts == np.floor(t.position / q))
    k = int(np.argmax(t.omega))
    assert t.rotor_angle[k] > t.worm_angle[k] > t.position[k]
    # The mesh spring carries what accelerates the wheel: T₂ ≈ k₂(θ_k − θ_w) (+ damping).
    k2 = plant.mesh_stiffness
    assert np.allclose(t.mesh_torque, k2 * (t.worm_angle - t.position),
                       atol=0.05 * np.abs(t.mesh_torque).max())
    # In the clutch's dead band the shaft carries nothing.
    gap = np.abs(t.rotor_angle - t.worm_angle) < plant.dead_band / 2 * (1 - 1e-9)
    assert np.all(t.shaft_torque[gap] == 0.0)
    assert t.summary["fault"] is None and "compliant" in repr(t)
    frame_cols = set(COMPLIANT_COLUMNS)
    pd = pytest.importorskip("pandas")
    assert frame_cols <= set(t.to_pandas().columns) and isinstance(t.to_pandas(), pd.DataFrame)


def test_rigid_trace_has_no_compliant_columns():
    t = tw.simulate(tw.Plant(), tw.PD(), 1.0, 0.2, 1)
    assert not t.compliant
    for name in COMPLIANT_COLUMNS:
        assert getattr(t, name) is None
    assert list(t.columns()) == list(COLUMNS)


def test_compliant_trace_pickles():
    t = tw.simulate(tw.Plant(compliant=True), tw.Fuzzy2(), 1.0, 0.2, 2)
    back = pickle.loads(pickle.dumps(t))
    assert back.plant == t.plant and np.array_equal(back.mesh_torque, t.mesh_torque)


def test_compliant_move_logs_to_mcap(tmp_path):
    path = tmp_path / "move.mcap"
    t = tw.simulate(tw.Plant(compliant=True), tw.PD(), 1.0, 0.2, 2, mcap=path)
    log = tw.read_mcap(path)
    assert np.array_equal(np.asarray(log.samples["counts"]), t.counts)
    assert log.moves and log.moves[0].get("plant") == "compliant"
    assert log.config["extra"]["plants"][0]["compliant"]["mesh_stiffness"] == 1e6


def test_run_table_on_the_compliant_drive():
    p = tw.Plant(compliant=True)
    table = tw.run_table(p, targets_per_class=1, repeats=1)
    rigid = tw.run_table(targets_per_class=1, repeats=1)
    assert table.protocol["plant"]["compliant"]["mesh_stiffness"] == p.mesh_stiffness
    assert "plant" not in rigid.protocol
    assert "compliant drive" in str(table) and "compliant drive" in repr(table)
    assert "compliant" not in repr(rigid)
    assert [r["mean"] for r in table.rows] != [r["mean"] for r in rigid.rows]
    assert tw.Table.from_json(table.to_json()) == table
    with pytest.raises(ValueError, match="plant"):
        tw.run_table(tw.PD(), targets_per_class=1, repeats=1)


def _fuzzy_bound(tmp_path, name, plant, design):
    path = tmp_path / f"{name}.mcap"
    tw.run_table(plant, targets_per_class=1, repeats=1, design=design, mcap=path)
    c = tw.read_mcap(path).config["controllers"]
    assert c["fuzzy1"]["kp_max_ratio"] == c["fuzzy2"]["kp_max_ratio"]
    return c["fuzzy2"]["kp_max_ratio"]


def test_design_bounds_the_fuzzy_gain_on_the_plants_chain(tmp_path):
    configured = tw.Fuzzy2().kp_max_ratio
    compliant = tw.Plant(compliant=True)
    # Without a design the controllers run as given, on either plant.
    assert _fuzzy_bound(tmp_path, "plain-rigid", tw.Plant(), None) == configured
    assert _fuzzy_bound(tmp_path, "plain", compliant, None) == configured
    # With one, the lab's one design rule (run_table_with_design, reproduce): the bound of
    # the sampled loop on the plant's chain, far lower on the compliant drive.
    rigid = _fuzzy_bound(tmp_path, "rigid", tw.Plant(), tw.Plant())
    bound = _fuzzy_bound(tmp_path, "compliant", compliant, compliant)
    assert 1.0 <= bound < rigid / 2 and rigid <= configured
    # A rigid design model on the compliant plant: the bound of the plant's own drive.
    assert _fuzzy_bound(tmp_path, "rigid-design", compliant, tw.Plant()) == bound
    # A softer mesh lowers the limit further.
    soft = tw.Plant(compliant=True, mesh_stiffness=5e5)
    assert _fuzzy_bound(tmp_path, "soft", soft, soft) < bound


def test_identify_and_model_keep_the_drive():
    # Without a motor encoder the model has no drive section: the base's drive is kept.
    p = tw.Plant(compliant=True, motor_counts_per_rev=0)
    ident = tw.identify(p, seed=1)
    assert "drive" not in ident.model.to_dict()
    back = ident.model.to_plant(p)
    assert back.compliant and back.mesh_stiffness == p.mesh_stiffness
    assert back.inertia == pytest.approx(p.inertia, rel=0.1)


def test_identify_with_the_motor_encoder_finds_the_drive(tmp_path):
    # The default drive has a motor encoder: the identification fits the drive (inertia
    # split, stiffnesses, dead band) and the model file carries it.
    p = tw.Plant(compliant=True, encoder_noise=0.5)
    log = tmp_path / "drive.mcap"
    ident = tw.identify(p, seed=3, mcap=log)
    # The log replays the whole identification, the drive included.
    assert tw.identify_mcap(log).model.to_toml() == ident.model.to_toml()
    drive = ident.model.to_dict()["drive"]
    wheel = p.inertia - p.rotor_inertia - p.worm_inertia
    found_wheel = ident.model.to_dict()["inertia"] - drive["rotor_inertia"] - drive["worm_inertia"]
    for key in ["rotor_inertia", "worm_inertia", "shaft_stiffness", "mesh_stiffness"]:
        assert drive[key] == pytest.approx(getattr(p, key), rel=0.05), key
    assert found_wheel == pytest.approx(wheel, rel=0.05)
    one_count = 2 * math.pi / p.counts_per_rev
    assert abs(drive["dead_band"] - p.dead_band) < one_count
    # A base plant takes the identified drive; a model file keeps it.
    back = tw.Model.from_toml(ident.model.to_toml()).to_plant(tw.Plant(compliant=True))
    assert back.mesh_stiffness == drive["mesh_stiffness"]
    assert back.dead_band == drive["dead_band"]
