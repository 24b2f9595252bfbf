"""Packaging: version, typing files, the DESIGN §6 example, the command line."""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

import numpy as np

import pytwinworm as tw
from conftest import DESIGN_INPUTS, DESIGN_OUTPUT, DESIGN_RULES, REPO


def workspace_version() -> str:
    text = (REPO / "Cargo.toml").read_text(encoding="utf-8")
    section = text.split("[workspace.package]", 1)[1]
    m = re.search(r'^version\s*=\s*"([^"]+)"', section, re.M)
    assert m, "no version in [workspace.package]"
    return m.group(1)


def test_version_is_the_crate_version():
    assert tw.__version__ == workspace_version()
    assert tw._pytwinworm.__version__ == tw.__version__


def test_typing_files_are_installed():
    pkg = pathlib.Path(tw.__file__).parent
    assert (pkg / "py.typed").is_file()
    stub = (pkg / "_pytwinworm.pyi").read_text(encoding="utf-8")
    for name in ("class Mamdani", "class Plant", "class PD", "class Fuzzy2",
                 "def simulate_columns", "def run_table_json"):
        assert name in stub


def test_native_module_is_abi3():
    assert tw._pytwinworm.__file__.endswith(".abi3.so") or "abi3" in tw._pytwinworm.__file__ \
        or sys.platform == "win32"


def test_the_design_example_runs():
    m = tw.fuzzy.Mamdani(inputs=DESIGN_INPUTS, output=DESIGN_OUTPUT, rules=DESIGN_RULES,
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
