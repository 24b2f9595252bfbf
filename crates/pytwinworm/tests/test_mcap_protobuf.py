"""A ``reproduce --mcap`` log decoded by the PyPI readers alone (``mcap`` and
``mcap-protobuf-support``, as Foxglove decodes it) gives, field for field, what
``tw.read_mcap`` returns: the protobuf samples and the rules by which the fields they leave
out follow from the rest (docs/design.md, the telemetry section) are what the native reader
implements."""

from __future__ import annotations

import pathlib
from typing import Any, Dict, List

import numpy as np
import pytest
from mcap.reader import make_reader

import pytwinworm as tw
from pytwinworm.telemetry import SAMPLE_COLUMNS

import _cli
import _mcap

SATURATION = {"NONE": 0, "UPPER": 1, "LOWER": -1}


@pytest.fixture(scope="module")
def log_path(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    """A small two-plant ``reproduce --mcap`` log (the designed controllers of the true
    model, to skip the identification)."""
    path = tmp_path_factory.mktemp("protobuf") / "reproduce.mcap"
    _cli.run("reproduce", "--quiet", "--true-model", "--targets", "1", "--repeats", "1",
             "--mcap", str(path))
    return path


def independent(path: pathlib.Path) -> Dict[str, List[Any]]:
    """The sample columns of ``read_mcap``, rebuilt from the independently decoded messages
    by the documented rules: time is the log time, position ``counts · rad_per_count``,
    target ``counts + error_counts``, and error, p, d, when absent, the PD law's arithmetic."""
    columns: Dict[str, List[Any]] = {c: [] for c in SAMPLE_COLUMNS}
    rad_per_count = None
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message, s in _mcap.decoded(reader.iter_messages(log_time_order=False)):
            if channel.topic == "/twinworm/config":
                rad_per_count = s["rad_per_count"]
            if channel.topic != "/twinworm/sample":
                continue
            assert schema.encoding == "protobuf" and rad_per_count is not None
            error = s["error"] if s["error"] is not None else s["error_counts"] * rad_per_count
            row = {
                "move": s["move"],
                "tick": s["tick"],
                "time": message.log_time * 1e-9,
                "target": s["target"] if s["target"] is not None else s["counts"] + s["error_counts"],
                "counts": s["counts"],
                "position": s["counts"] * rad_per_count,
                "error_counts": s["error_counts"],
                "error": error,
                "velocity": s["velocity"],
                "torque": s["torque"],
                "p": s["p"] if s["p"] is not None else s["kp"] * error,
                "d": s["d"] if s["d"] is not None else -(s["kd"] * s["velocity"]),
                "i": s["i"],
                "kp": s["kp"],
                "kd": s["kd"],
                "delta_kp": s["delta_kp"],
                "saturation": SATURATION[s["saturation"]],
                "worm": "" if s["worm"] == "NO_WORM" else s["worm"],
                "fault": s["fault"] or None,
            }
            for name, value in row.items():
                columns[name].append(value)
    return columns


def test_the_independent_decoder_reads_what_read_mcap_reads(log_path: pathlib.Path) -> None:
    log = tw.read_mcap(log_path)
    mine = independent(log_path)
    n = len(log.samples["tick"])
    # Both plants, 12 moves each, 1500 ticks a move.
    assert n == 2 * 12 * 1500
    assert len(log.moves) == 24
    assert sorted(log.samples) == sorted(mine)
    for name in SAMPLE_COLUMNS:
        got = log.samples[name]
        want = mine[name]
        assert len(want) == n, name
        if isinstance(got, np.ndarray) and got.dtype.kind == "f":
            # Bit for bit: the same IEEE arithmetic, and NaN where NaN.
            assert np.array_equal(got, np.asarray(want, dtype=float), equal_nan=True), name
        else:
            assert list(got) == want, name
    # The columns vary as a log of real moves does (a check that could fail on a log of
    # zeros): nonzero errors and torques, and both worms in mesh.
    assert (log.samples["error_counts"] != 0).any() and (log.samples["torque"] != 0).any()
    assert {"A", "B"} <= set(log.samples["worm"])
