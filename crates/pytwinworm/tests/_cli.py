"""Runs the twinworm CLI from the tests: ``$TWINWORM_BIN`` names the binary, else it is
built and run with ``cargo run --release`` (the build is incremental; the same profile as
the wheel, so a rebuild is short)."""

from __future__ import annotations

import os
import pathlib
import shlex
import subprocess

REPO = pathlib.Path(__file__).resolve().parents[3]


def run(*args: str) -> str:
    """Runs ``twinworm ARGS...`` at the repository root; returns its stdout (the test fails
    with its stderr if it exits non-zero)."""
    binary = os.environ.get("TWINWORM_BIN")
    command = [binary] if binary else ["cargo", "run", "--release", "--quiet", "--"]
    done = subprocess.run(command + list(args), cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, f"{shlex.join(command + list(args))}:\n{done.stderr}"
    return done.stdout
