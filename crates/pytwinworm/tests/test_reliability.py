"""Reliability at the Python boundary: corrupted and cut logs read in-process with a warning
or a ValueError (never an interpreter abort), the command line's limits are Python's, and a
log whose writer got SIGINT reads with the PyPI ``mcap`` package's default reader.

The SIGINT case runs the CLI: ``$TWINWORM_BIN`` names the binary, else it is built with
``cargo build --bin twinworm`` (the test profile's binary, already built by ``cargo test``).
"""

from __future__ import annotations

import os
import pathlib
import signal
import struct
import subprocess
import time
import warnings

import pytest
from mcap.reader import make_reader

import pytwinworm as tw

REPO = pathlib.Path(__file__).resolve().parents[3]
CHUNK = 0x06


def records(data: bytes):
    """The top-level records after the magic as (offset, opcode, total length), up to the
    data-end record, parsed here independently of the reader under test."""
    out, at = [], 8
    while at + 9 <= len(data):
        op = data[at]
        (length,) = struct.unpack_from("<Q", data, at + 1)
        out.append((at, op, 9 + length))
        if op == 0x0F:
            break
        at += 9 + length
    return out


@pytest.fixture(scope="module")
def sim_log(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    path = tmp_path_factory.mktemp("logs") / "sim.mcap"
    tw.simulate(tw.Plant(), tw.PD(), target=1.0, duration=1.5, seed=2, mcap=path)
    return path.read_bytes()


def read_bytes(tmp_path: pathlib.Path, data: bytes, name: str = "x.mcap"):
    path = tmp_path / name
    path.write_bytes(data)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = tw.read_mcap(path)
    return log, [w for w in caught if issubclass(w.category, RuntimeWarning)]


def test_the_intact_log_reads_without_a_warning(sim_log, tmp_path):
    log, caught = read_bytes(tmp_path, sim_log)
    assert log.truncated is None and not caught
    assert len(log.samples["tick"]) == 1500 and len(log.moves) == 1


def test_every_bit_flip_of_a_chunk_header_and_payload_reads_or_warns(sim_log, tmp_path):
    full, _ = read_bytes(tmp_path, sim_log)
    start, _, length = [r for r in records(sim_log) if r[1] == CHUNK][1]
    header = 9 + 8 + 8 + 8 + 4 + 4 + 4 + 8
    spots = list(range(start, start + header)) + \
        [start + header + i * (length - header) // 8 for i in range(8)]
    flips = warned = 0
    for at in spots:
        for bit in range(8):
            data = bytearray(sim_log)
            data[at] ^= 1 << bit
            log, caught = read_bytes(tmp_path, bytes(data))
            flips += 1
            n = len(log.samples["tick"])
            # What was read is a prefix of the intact log.
            assert (log.samples["counts"] == full.samples["counts"][:n]).all()
            if log.truncated is not None:
                warned += 1
                assert caught and "at byte" in str(caught[0].message)
                assert log.truncated.startswith("at byte ")
            else:
                # Not reported: nothing changed (only the chunk's two time fields are
                # unchecked).
                assert n == 1500 and not caught
    assert flips >= 400
    assert warned >= flips - 128, (warned, flips)


def test_the_flip_that_used_to_abort_names_the_chunk_offset(sim_log, tmp_path):
    start = [r for r in records(sim_log) if r[1] == CHUNK][1][0]
    data = bytearray(sim_log)
    data[start + 9 + 16 + 7] ^= 0x02  # the chunk's uncompressed size: 2^57 bytes claimed
    log, caught = read_bytes(tmp_path, bytes(data))
    assert log.truncated.startswith(f"at byte {start} ")
    assert "uncompressed bytes" in log.truncated and caught
    assert log.config is not None and len(log.samples["tick"]) == 0


@pytest.mark.parametrize("cut", [9, 100, 500, 2000, 5000, -200, -40, -1])
def test_a_cut_log_reads_its_prefix_with_a_warning(sim_log, tmp_path, cut):
    log, caught = read_bytes(tmp_path, sim_log[:cut])
    assert log.truncated is not None and caught
    assert len(log.samples["tick"]) in (0, 1500)


def test_an_endless_file_and_a_foreign_file_are_value_errors():
    with pytest.raises(ValueError, match="not an MCAP file"):
        tw.read_mcap("/dev/zero")
    with pytest.raises(ValueError, match="not an MCAP file"):
        tw.read_mcap(REPO / "Cargo.toml")
    with pytest.raises(OSError):
        tw.read_mcap(REPO / "no-such-file.mcap")


def test_a_cut_identification_log_is_identified_with_a_warning_or_refused(tmp_path):
    path = tmp_path / "id.mcap"
    tw.identify(mcap=path)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) - 200])
    with pytest.warns(RuntimeWarning, match="incomplete"):
        tw.identify_mcap(cut)
    # A third of it: an experiment is missing, which the analysis names.
    cut.write_bytes(data[: len(data) // 3])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises((ValueError, RuntimeError), match="no breakaway ramp|missing"):
            tw.identify_mcap(cut)


def test_python_and_the_command_line_share_the_limits():
    limits = tw.parameter_limits()
    lo, hi, _ = limits["targets_per_class"]
    assert (lo, hi) == (1, 100_000)
    assert limits["repeats"][:2] == (1, 100_000)
    assert limits["inertia"][2] == "kg·m²"
    for bad in (hi + 1, 2**32, 2**64 - 1):
        with pytest.raises(ValueError, match=f"targets_per_class.*{lo}, {hi}"):
            tw.run_table(targets_per_class=bad, repeats=1)
    with pytest.raises(ValueError, match="targets_per_class x repeats"):
        tw.run_table(targets_per_class=hi, repeats=hi)


def test_an_endless_model_file_is_refused_while_reading():
    with pytest.raises(ValueError, match="longer than 1048576 bytes"):
        tw.Model.load("/dev/zero")


def test_an_unwritable_log_path_fails_before_the_table_runs(tmp_path):
    with pytest.raises(OSError, match="no-such-dir"):
        tw.run_table(targets_per_class=1, repeats=1, mcap=tmp_path / "no-such-dir" / "t.mcap")


def test_a_move_shorter_than_one_period_is_refused():
    with pytest.raises(ValueError, match="duration: at least one control period"):
        tw.simulate(tw.Plant(), tw.PD(), target=1.0, duration=1e-4)


def partial_of(path: pathlib.Path):
    """The partial file a run is writing ``path`` into (``NAME.XXXXXX.part`` beside it,
    renamed over ``path`` once complete), or None."""
    found = sorted(path.parent.glob(path.name + ".*.part"))
    return found[0] if found else None


def wait_for_partial(proc: subprocess.Popen, path: pathlib.Path, size: int) -> pathlib.Path:
    """Waits until the partial file of ``path`` holds ``size`` bytes, the run still going."""
    deadline = time.monotonic() + 300
    while True:
        assert proc.poll() is None, "the run ended before it was stopped"
        partial = partial_of(path)
        if partial is not None and partial.stat().st_size >= size:
            return partial
        assert time.monotonic() < deadline, "nothing was logged"
        time.sleep(0.02)


def old_file(path: pathlib.Path) -> bytes:
    """Writes bytes no run writes to ``path``: what must survive."""
    data = b"the user's file, not to be lost\n" * 128
    path.write_bytes(data)
    return data


def test_a_failed_identification_leaves_an_existing_log_as_it_was(tmp_path):
    # 1000 counts of encoder noise is within its range, but the fit then fails after most
    # of the log is written: the log used to be left cut off, the old file lost.
    path = tmp_path / "id.mcap"
    old = old_file(path)
    with pytest.raises(RuntimeError, match="identification"):
        tw.identify(tw.Plant(encoder_noise=1000.0), mcap=path)
    assert path.read_bytes() == old
    assert partial_of(path) is None


def test_a_failed_table_leaves_an_existing_log_as_it_was(tmp_path):
    # The log's path is checked first, the design (an identification that fails) comes
    # after: the file used to be truncated to 0 bytes there.
    path = tmp_path / "table.mcap"
    old = old_file(path)
    with pytest.raises(RuntimeError):
        tw.run_table(tw.Plant(encoder_noise=1000.0), targets_per_class=1, repeats=1,
                     mcap=path)
    assert path.read_bytes() == old
    assert partial_of(path) is None


def test_saves_replace_a_file_only_when_complete(tmp_path):
    model = tw.Model.of_plant(tw.Plant())
    path = tmp_path / "model.toml"
    old_file(path)
    path.chmod(0o640)
    model.save(path)
    assert tw.Model.load(path).to_toml() == model.to_toml()
    assert (path.stat().st_mode & 0o777) == 0o640
    fll = tmp_path / "paper.fll"
    old = old_file(fll)
    tw.fuzzy.paper_two_input().save(fll)
    assert fll.read_bytes() != old and tw.fuzzy.load(fll).input_names == ["error", "velocity"]
    with pytest.raises(OSError, match="no-such-dir"):
        model.save(tmp_path / "no-such-dir" / "m.toml")
    with pytest.raises(OSError, match="cannot write"):
        model.save(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.toml", "paper.fll"]


def twinworm_binary() -> str:
    binary = os.environ.get("TWINWORM_BIN")
    if binary:
        return binary
    subprocess.run(["cargo", "build", "--quiet", "--bin", "twinworm"], cwd=REPO, check=True)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return str(target / "debug" / "twinworm")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_log_interrupted_by_a_signal_reads_with_the_default_mcap_reader(tmp_path, sig):
    path = tmp_path / "run.mcap"
    proc = subprocess.Popen(
        [twinworm_binary(), "reproduce", "--plant", "rigid", "--true-model", "--quiet",
         "--targets", "50", "--repeats", "10", "--mcap", str(path)],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_partial(proc, path, 200_000)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted by a signal" in err
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        topics = [channel.topic for _, channel, _ in reader.iter_messages()]
    moves = topics.count("/twinworm/move")
    assert 0 < moves < 6000
    assert topics.count("/twinworm/sample") == 1500 * moves
    assert summary.statistics.message_count == len(topics)
    assert f"the {moves} moves" in err


def test_a_killed_log_reads_as_the_readme_shows(tmp_path):
    import io
    import struct as struct_

    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader

    target = tmp_path / "killed.mcap"
    old = old_file(target)
    proc = subprocess.Popen(
        [twinworm_binary(), "reproduce", "--plant", "rigid", "--true-model", "--quiet",
         "--targets", "50", "--repeats", "10", "--mcap", str(target)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        path = wait_for_partial(proc, target, 200_000)
    finally:
        proc.kill()
        proc.wait()
    # The file at the log's path is as it was; the killed run's log is its partial file.
    assert target.read_bytes() == old
    with pytest.warns(RuntimeWarning, match="incomplete"):
        log = tw.read_mcap(path)
    assert log.truncated.startswith("at byte ") and len(log.moves) > 0
    topics = []
    with open(path, "rb") as f:
        reader = NonSeekingReader(io.BytesIO(f.read()))
        try:
            for _, channel, _ in reader.iter_messages(log_time_order=False):
                topics.append(channel.topic)
        except (McapError, struct_.error):
            pass
    # The streaming reader sees at least the moves ours recovered.
    assert topics.count("/twinworm/move") >= len(log.moves)
