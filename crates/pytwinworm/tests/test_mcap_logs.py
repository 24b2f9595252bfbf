"""The MCAP logs of the twinworm CLI, read with nothing but the PyPI `mcap` package (and
`mcap-protobuf-support` for the protobuf samples, see `_mcap`).

The logs come from the CLI (`twinworm simulate --mcap` and `twinworm reproduce --mcap`):
`$TWINWORM_BIN` names the binary, else it is run with `cargo run --release`. A log written
elsewhere can be checked instead with `TWINWORM_MCAP=/path/to/simulate.mcap`.

Checked: the channels and their encodings (protobuf samples with a FileDescriptorSet, JSON
with a JSON schema for the rest, or JSON samples with `--mcap-encoding json`), every sample
present and in order with its fields, log time = simulated time, the move summaries against
the samples, the configuration, and that a truncated copy still yields its complete chunks.
"""

from __future__ import annotations

import io
import json
import os
import pathlib
import shlex
import struct
import subprocess

import pytest
from mcap.exceptions import McapError
from mcap.reader import NonSeekingReader, make_reader

import _mcap

REPO = pathlib.Path(__file__).resolve().parents[3]
TICKS = 1500  # a 1.5 s move window at 1 ms
SAMPLE, MOVE, CONFIG = "/twinworm/sample", "/twinworm/move", "/twinworm/config"


def cli(*args: str) -> None:
    """Runs the twinworm CLI with `args`."""
    binary = os.environ.get("TWINWORM_BIN")
    command = [binary] if binary else ["cargo", "run", "--release", "--quiet", "--"]
    done = subprocess.run(command + list(args), cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, f"{shlex.join(command + list(args))}:\n{done.stderr}"


@pytest.fixture(scope="module")
def simulate_log(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    given = os.environ.get("TWINWORM_MCAP")
    if given:
        return pathlib.Path(given)
    path = tmp_path_factory.mktemp("mcap") / "simulate.mcap"
    cli("simulate", "--controller", "fuzzy2", "--target-deg", "37", "--mcap", str(path))
    return path


@pytest.fixture(scope="module")
def table_log(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    path = tmp_path_factory.mktemp("mcap") / "reproduce.mcap"
    cli("reproduce", "--quiet", "--true-model", "--plant", "rigid", "--targets", "1",
        "--repeats", "1", "--mcap", str(path))
    return path


@pytest.fixture(scope="module")
def simulate_json_log(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    path = tmp_path_factory.mktemp("mcap") / "simulate-json.mcap"
    cli("simulate", "--controller", "fuzzy2", "--target-deg", "37", "--mcap", str(path),
        "--mcap-encoding", "json")
    return path


def messages(data: bytes, topic: str) -> list[tuple[int, dict]]:
    """(log time, decoded message) of every message on `topic`, in file order."""
    reader = make_reader(io.BytesIO(data))
    found = _mcap.decoded(reader.iter_messages(topics=[topic], log_time_order=False))
    return [(m.log_time, body) for _, _, m, body in found]


def test_samples_are_protobuf_and_the_rest_json(simulate_log: pathlib.Path) -> None:
    with open(simulate_log, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    topics = {c.topic: c for c in summary.channels.values()}
    assert set(topics) >= {SAMPLE, MOVE, CONFIG}
    for channel in topics.values():
        schema = summary.schemas[channel.schema_id]
        if channel.topic == SAMPLE:
            # Foxglove's form: the message's full name, its FileDescriptorSet as the schema.
            assert channel.message_encoding == "protobuf"
            assert schema.encoding == "protobuf"
            assert schema.name == "twinworm.Sample"
            assert {"move", "tick", "counts", "error_counts", "torque"} <= _mcap.schema_fields(schema)
        else:
            assert channel.message_encoding == "json"
            assert schema.encoding == "jsonschema"
            assert json.loads(schema.data)["type"] == "object"
    counts = summary.statistics.channel_message_counts
    assert counts[topics[SAMPLE].id] == TICKS
    assert counts[topics[MOVE].id] == 1
    assert counts[topics[CONFIG].id] == 1


def test_every_sample_is_present_in_order(simulate_log: pathlib.Path) -> None:
    data = simulate_log.read_bytes()
    with open(simulate_log, "rb") as f:
        summary = make_reader(f).get_summary()
    channel = next(c for c in summary.channels.values() if c.topic == SAMPLE)
    fields = _mcap.schema_fields(summary.schemas[channel.schema_id])
    samples = messages(data, SAMPLE)
    (_, move), = messages(data, MOVE)
    assert [s["tick"] for _, s in samples] == list(range(TICKS))
    assert all(s["move"] == 0 for _, s in samples)
    for log_time, s in samples:
        assert set(s) == fields
        # Log time is simulated time: 1 ms per tick, in ns (the sample's time is its log time).
        assert log_time == s["tick"] * 1_000_000
        # The target is the move's; a sample writes it only when counts + error_counts cannot.
        assert s["target"] is None
        assert s["error_counts"] == move["target"] - s["counts"]
        assert s["saturation"] in ("NONE", "UPPER", "LOWER")
        assert s["worm"] in ("A", "B", "NO_WORM")
        assert s["fault"] == ""
    last = samples[-1][1]
    assert move["ticks"] == TICKS
    assert move["final_counts"] == last["counts"]
    assert move["final_error"] == last["error_counts"] == move["target"] - last["counts"]
    assert move["controller"] == "fuzzy2"
    (_, config), = messages(data, CONFIG)
    assert isinstance(config["crate_version"], str)
    assert config["kind"] == "simulate"
    assert config["plant"]["inertia"] > 0


def test_a_table_log_has_every_move_in_order(table_log: pathlib.Path) -> None:
    data = table_log.read_bytes()
    moves = [m for _, m in messages(data, MOVE)]
    assert len(moves) == 12  # 4 controllers x 3 classes x 1 target x 1 repeat
    assert [m["move"] for m in moves] == list(range(12))
    assert {m["controller"] for m in moves} == {"pd", "fuzzy1", "fuzzy2", "pdf"}
    samples = messages(data, SAMPLE)
    assert len(samples) == 12 * TICKS
    times = [t for t, _ in samples]
    assert all(a < b for a, b in zip(times, times[1:])), "log time must increase"
    for k, (_, s) in enumerate(samples):
        assert (s["move"], s["tick"]) == divmod(k, TICKS)


def test_a_truncated_log_yields_its_complete_chunks(table_log: pathlib.Path) -> None:
    data = table_log.read_bytes()
    full = [(s["move"], s["tick"]) for _, s in messages(data, SAMPLE)]
    cut = data[: int(len(data) * 0.6)]
    got: list[tuple[int, int]] = []
    moves: list[int] = []
    # The cut-off file ends in the middle of a record: reading stops with an error (the
    # `mcap` package raises its own or, inside a record header, struct's), after every
    # message of the complete chunks.
    with pytest.raises((McapError, struct.error)):
        reader = NonSeekingReader(io.BytesIO(cut))
        for _, channel, _, body in _mcap.decoded(reader.iter_messages(log_time_order=False)):
            if channel.topic == SAMPLE:
                got.append((body["move"], body["tick"]))
            elif channel.topic == MOVE:
                moves.append(body["move"])
    # Every move summary closes a chunk: complete moves come back whole, in order.
    assert len(moves) >= 3, moves
    assert moves == list(range(len(moves)))
    assert got == full[: len(got)]
    assert len(got) >= len(moves) * TICKS


def test_json_samples_keep_every_field_with_their_json_schema(
        simulate_json_log: pathlib.Path) -> None:
    data = simulate_json_log.read_bytes()
    with open(simulate_json_log, "rb") as f:
        summary = make_reader(f).get_summary()
    channel = next(c for c in summary.channels.values() if c.topic == SAMPLE)
    assert channel.message_encoding == "json"
    required = json.loads(summary.schemas[channel.schema_id].data)["required"]
    samples = messages(data, SAMPLE)
    assert [s["tick"] for _, s in samples] == list(range(TICKS))
    for log_time, s in samples:
        assert set(required) <= set(s), set(required) - set(s)
        assert log_time == s["tick"] * 1_000_000
        assert abs(s["time"] - s["tick"] * 1e-3) < 1e-12
        assert s["error_counts"] == s["target"] - s["counts"]
        assert s["saturation"] in ("none", "upper", "lower")
        assert s["worm"] in ("A", "B", None)
    (_, move), = messages(data, MOVE)
    last = samples[-1][1]
    assert move["final_error"] == last["target"] - last["counts"]
