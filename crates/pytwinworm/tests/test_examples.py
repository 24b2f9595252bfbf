"""The scripts of ``examples/`` run against the installed module: each exits 0 and ends with
its own summary line, ``<name with spaces>: ...`` (``quick_start.py`` prints
``quick start: ...``). Every ``*.py`` there is collected, so a new example is a test at once.
"""

from __future__ import annotations

import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))


def test_the_examples_are_found():
    names = {p.name for p in SCRIPTS}
    assert {"quick_start.py", "dask_sweep.py", "pandas_log.py", "import_fis.py"} <= names, names


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_runs(script: pathlib.Path, tmp_path: pathlib.Path):
    # From another directory: an example finds its files from its own path, not the cwd.
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, f"{script.name} failed:\n{done.stdout}\n{done.stderr}"
    lines = done.stdout.strip().splitlines()
    summary = script.stem.replace("_", " ") + ":"
    assert lines and lines[-1].startswith(summary), (
        f"{script.name}: expected a last line starting with {summary!r}, got:\n{done.stdout}")
