"""Packaging: version, typing files, the README example system, the command line."""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

import numpy as np

import pytwinworm as tw
from pytwinworm import _testing
from conftest import README_INPUTS, README_OUTPUT, README_RULES, REPO


def workspace_version() -> str:
    text = (REPO / "Cargo.toml").read_text(encoding="utf-8")
    section = text.split("[workspace.package]", 1)[1]
    m = re.search(r'^version\s*=\s*"([^"]+)"', section, re.M)
    assert m, "no version in [workspace.package]"
    return m.group(1)


def test_version_is_the_crate_version():
    assert tw.__version__ == workspace_version()
    assert tw._pytwinworm.__version__ == tw.__version__


def package_version(manifest: pathlib.Path) -> str:
    """The `version` of a manifest's [package] table; `workspace` when it is inherited."""
    text = manifest.read_text(encoding="utf-8")
    m = re.search(r"^\[package\]\n(.*?)(?=^\[)", text + "\n[", re.M | re.S)
    assert m, f"{manifest}: no [package] table"
    if re.search(r"^version\.workspace\s*=\s*true\s*$", m.group(1), re.M):
        return "workspace"
    v = re.search(r'^version\s*=\s*"([^"]+)"', m.group(1), re.M)
    assert v, f"{manifest}: [package] has no version"
    return v.group(1)


def test_every_crate_has_the_workspace_version():
    # One version for the whole release: the wheel's (above), every crate of the workspace, the
    # requirements on our own crates, and the firmware workspace's crates, which cannot inherit
    # it. The fuzz crate is left out: cargo-fuzz crates are never published and keep 0.0.0.
    version = workspace_version()
    members = [REPO / "Cargo.toml", *sorted(REPO.glob("crates/*/Cargo.toml"))]
    firmware = [REPO / "firmware" / "Cargo.toml", *sorted(REPO.glob("firmware/*/Cargo.toml"))]
    assert len(members) >= 10 and len(firmware) >= 2
    for manifest in members:
        assert package_version(manifest) == "workspace", manifest
    for manifest in firmware:
        assert package_version(manifest) == version, manifest
    root = (REPO / "Cargo.toml").read_text(encoding="utf-8")
    ours = re.findall(r'^(twinworm-[\w-]+) = \{ path = "[^"]*"(.*)\}$', root, re.M)
    assert len(ours) >= 8
    for name, rest in ours:
        required = re.search(r'version = "([^"]+)"', rest)
        # An unpublished crate (twinworm-hil) carries no version requirement at all.
        assert required is None or required.group(1) == version, name


def test_typing_files_are_installed():
    pkg = pathlib.Path(tw.__file__).parent
    assert (pkg / "py.typed").is_file()
    stub = (pkg / "_pytwinworm.pyi").read_text(encoding="utf-8")
    for name in ("class Mamdani", "class Plant", "class PD", "class Fuzzy2",
                 "def simulate_columns", "class TableData", "def run_table"):
        assert name in stub


def test_native_module_is_abi3():
    assert tw._pytwinworm.__file__.endswith(".abi3.so") or "abi3" in tw._pytwinworm.__file__ \
        or sys.platform == "win32"


def test_the_readme_example_runs():
    m = tw.fuzzy.Mamdani(inputs=README_INPUTS, output=README_OUTPUT, rules=README_RULES,
                         no_rule=None, defuzzifier="centroid")
    y = m.evaluate(0.3, 0.5)
    assert y is None or isinstance(y, float)
    e = np.array([0.3, 0.9, 0.0])
    v = np.array([0.5, 0.0, -1.0])
    out = m.evaluate_many(np.array(e), np.array(v))
    assert out.dtype == np.float64 and out.shape == (3,)
    for k in range(3):
        one = m.evaluate(e[k], v[k])
        assert (np.isnan(out[k]) and one is None) or out[k] == one
    # At (0, -1) no rule fires: NaN in arrays, None for a single evaluation.
    assert np.isnan(out[2]) and m.evaluate(0.0, -1.0) is None
    for d in ("centroid:1001", "weighted_average"):
        assert isinstance(m.with_options(defuzzifier=d).evaluate(0.9, 0.0), float)


def test_module_command_line_help():
    r = subprocess.run([sys.executable, "-m", "pytwinworm", "--version"],
                       capture_output=True, text=True, check=True)
    assert r.stdout.strip() == tw.__version__


def test_public_names():
    for name in tw.__all__:
        assert hasattr(tw, name), name
    # The test hooks live in pytwinworm._testing only: neither the package nor the native
    # module's own namespace offers them.
    for module in (tw, tw._pytwinworm):
        hooks = [n for n in dir(module) if n.startswith("reference_") or "serde_fields" in n]
        assert hooks == [], (module, hooks)
    assert "_testing" not in tw.__all__
    assert callable(_testing.reference_run_move)
    # tw.sweep is the design sweep, a function; the sensitivity sweep's module has its own name.
    assert callable(tw.sweep) and type(tw.sweep).__name__ == "function"
    assert tw.sweep is tw.design_sweep.sweep and tw.sensitivity.sweep_paper is tw.sweep_paper
    assert isinstance(tw.PD(), tw.Controller) and isinstance(tw.PDF(), tw.Controller)
    assert tw.fuzzy.Mamdani is tw._pytwinworm.Mamdani


def test_the_readme_example_runs(tmp_path, monkeypatch):
    readme = (REPO / "crates" / "pytwinworm" / "README.md").read_text(encoding="utf-8")
    code = readme.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - our own README
    assert isinstance(namespace["table"], tw.Table)
    assert abs(namespace["t"].final_error) <= 1


#: The keywords of `Plant` before they were derived from the serde form of `Params`; users
#: and the other tests spell them so.
PLANT_KEYWORDS = [
    "inertia", "period", "teeth", "dac_bits", "dac_min_v", "dac_max_v", "motor_gain",
    "gear_ratio", "torque_limit", "counts_per_rev", "encoder_noise", "static_friction_a",
    "dynamic_friction_a", "static_friction_b", "dynamic_friction_b", "preload_drag", "viscous",
    "zero_velocity_band", "variation", "lugre_stiffness", "lugre_damping",
    "lugre_stribeck_velocity", "lugre_substep", "stribeck_velocity",
]


def test_plant_parameters_are_the_serde_fields():
    serde = _testing.plant_serde_fields()
    keywords = [k for k, _ in tw.Plant.PARAMETERS]
    assert keywords == list(tw.Plant.PATHS) == PLANT_KEYWORDS
    assert all(what for _, what in tw.Plant.PARAMETERS)
    leaves = list(tw.Plant.PATHS.values())
    assert len(set(leaves)) == len(leaves)
    assert set(leaves) <= set(serde)
    # Every serde key is a parameter, a section holding parameters, or inside one parameter's
    # value (a profile's mean, the DAC's bits); nothing of Params is left without a keyword.
    for key in serde:
        inside = [p for p in leaves if key == p or key.startswith(p + ".")]
        section = [p for p in leaves if p.startswith(key + ".")]
        assert len(inside) + bool(section) == 1, key
    # The validation errors name the serde path; the message names the keyword.
    for keyword, path in tw.Plant.PATHS.items():
        assert path.split(".")[-1] in keyword or keyword == "dac_bits", (keyword, path)


def test_plant_round_trips_every_parameter():
    p = tw.Plant(dac_bits=None, counts_per_rev=4096, lugre_substep=2e-6, variation=0.0,
                 static_friction_b=(12.0, ((1, 1.0, 0.2), (90, 0.5, 0.1))))
    assert tw.Plant(**p.params()) == p
    assert p.dac_bits is None and p.counts_per_rev == 4096 and p.lugre_substep == 2e-6
    assert p.static_friction_b == (12.0, ((1, 1.0, 0.2), (90, 0.5, 0.1)))
    assert repr(p).startswith("Plant(dac_bits=None, counts_per_rev=4096, ")
    assert repr(tw.Plant()) == "Plant()"
    assert tw.Plant(model="frictionless").model == "frictionless"
