"""``pytwinworm.Board`` against the QEMU board of ``scripts/board-sim`` (and, for what only a
real board does, the in-process test board of ``pytwinworm._testing.serve_board``).

QEMU runs in real time (1 s of moves takes 1 s), so the moves here are short and few: one
``simulate``, a Table 1 of one target and one repeat with a short window, and an
identification with the quick configuration shortened further.
"""

from __future__ import annotations

import math
import os
import pathlib
import queue
import signal
import subprocess
import threading
from typing import Iterator

import pytest

import pytwinworm as tw
from pytwinworm import _testing

from conftest import REPO

mcap_reader = pytest.importorskip("mcap.reader")

#: How long the launcher may take to print its address: it builds the image first when stale.
START_TIMEOUT = 600.0


@pytest.fixture(scope="session")
def board_address() -> Iterator[str]:
    """Starts ``scripts/board-sim --port 0`` and gives its address; stops it at the end."""
    proc = subprocess.Popen([str(REPO / "scripts" / "board-sim"), "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                            start_new_session=True)
    lines: "queue.Queue[str]" = queue.Queue()

    def pump() -> None:
        # Reads the launcher's stdout to its end, so that the board's console never blocks.
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.put(line)
        lines.put("")

    threading.Thread(target=pump, daemon=True).start()
    try:
        try:
            first = lines.get(timeout=START_TIMEOUT)
        except queue.Empty:
            pytest.fail(f"scripts/board-sim printed no address in {START_TIMEOUT} s")
        prefix = "board-sim: "
        if not first.startswith(prefix):
            pytest.fail(f"scripts/board-sim did not start: {first!r}")
        yield first[len(prefix):].strip()
    finally:
        # SIGTERM to the launcher's group stops QEMU with it; a launcher that does not go is
        # killed.
        try:
            os.killpg(proc.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)


@pytest.fixture()
def board(board_address: str) -> Iterator[tw.Board]:
    """An open board on a fresh rigid table (seed 1), its fault cleared and its defaults."""
    with tw.Board(board_address, timeout=5) as b:
        if b.status()["fault"] is not None:
            b.clear_fault()
        b.select_plant("rigid", seed=1)
        yield b


def test_handshake_and_info(board: tw.Board) -> None:
    info = board.info
    assert info["protocol"] >= 1 and isinstance(info["interface"], int)
    assert info["firmware"]
    caps = info["capabilities"]
    assert caps["simulated"] is True
    assert caps["float"] == "f32"
    assert math.isclose(caps["period"], tw.Plant().period)
    assert caps["counts_per_rev"] == tw.Plant().counts_per_rev
    status = board.status()
    assert status["state"] == "idle" and status["fault"] is None
    assert set(status["link"]) >= {"frames", "crc_errors", "malformed"}
    assert "simulated" in repr(board) and "open" in repr(board)


def test_with_closes_the_link_also_on_an_exception(board_address: str) -> None:
    with pytest.raises(KeyError):
        with tw.Board(board_address) as b:
            assert not b.closed
            raise KeyError("inside the block")
    assert b.closed
    with pytest.raises(tw.BoardError, match="closed"):
        b.status()
    b.close()  # twice is harmless
    # The link was given back: a second Board connects and shakes hands.
    with tw.Board(board_address) as again:
        assert again.info == b.info
        assert again.status()["state"] == "idle"


def test_simulate_on_the_board_is_the_same_move(board: tw.Board) -> None:
    target = 0.5
    on_board = tw.simulate(board, tw.Fuzzy2(), target=target, duration=0.6, seed=1)
    assert isinstance(on_board, tw.Trace) and len(on_board) == 600
    # The board's move equals the same f32 move on the same table in this process, bit for
    # bit (the lab checks every tick, and the trajectory hash).
    assert on_board.summary["checked"] is True
    assert on_board.summary["end"] == "completed"
    assert isinstance(on_board.summary["hash"], int)
    assert isinstance(on_board.controller, tw.Fuzzy2)
    # The package's own f64 simulation of the move lands on the same count, within one.
    host = tw.simulate(tw.Plant(), tw.Fuzzy2(), target=target, duration=0.6, seed=1)
    assert abs(on_board.counts[-1] - host.counts[-1]) <= 1
    assert on_board.summary["target_counts"] == host.summary["target_counts"]
    # What a board cannot measure is NaN; what it read is there.
    assert math.isnan(on_board.omega[0]) and not math.isnan(on_board.kp[-1])
    with pytest.raises(ValueError, match="fault"):
        tw.simulate(board, tw.Fuzzy2(), target=target, fault="stuck-encoder")


def test_run_table_on_the_board_logs_the_schema(board: tw.Board, tmp_path: pathlib.Path) -> None:
    path = tmp_path / "table.mcap"
    calls = []
    table = tw.run_table(board, targets_per_class=1, repeats=1, window=0.4, design="true",
                         mcap=path, progress=lambda done, total: calls.append((done, total)))
    assert isinstance(table, tw.Table)
    moves = {(r["class"], r["controller"]) for r in table.rows}
    assert len(moves) == 12
    with open(path, "rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    assert summary is not None
    topics = {c.topic: c.id for c in summary.channels.values()}
    log = tw.read_mcap(path)
    sample, move, config = "/twinworm/sample", "/twinworm/move", "/twinworm/config"
    assert {sample, move, config} <= set(topics), topics
    counts = summary.statistics.channel_message_counts
    assert counts[topics[move]] == 12
    assert counts[topics[sample]] == 12 * 400
    assert len(log.moves) == 12
    assert calls and calls[-1][0] <= calls[-1][1]


def test_identify_on_the_board_gives_a_model(board: tw.Board, tmp_path: pathlib.Path) -> None:
    # The quick configuration, shortened to the fewest experiments that still fit a model.
    path = tmp_path / "identify.mcap"
    found = tw.identify(board, quick=True, config=IDENTIFY_SMALL, mcap=path)
    assert isinstance(found, tw.Identification)
    inertia = found.model.to_dict()["inertia"]
    assert math.isclose(inertia, tw.Plant().inertia, rel_tol=0.2)
    # The log holds the whole run: its analysis alone gives the same model.
    assert tw.identify_mcap(path).model.to_toml() == found.model.to_toml()
    with pytest.raises(ValueError, match="seed"):
        tw.identify(board, seed=3)
    with pytest.raises(ValueError, match="no_such_field"):
        tw.identify(board, config={"no_such_field": 1})


#: The smallest identification configuration the tests use on a board.
#: About 16 s of experiments at 1 kHz (the quick configuration takes about 170 s): a tenth of a
#: revolution per direction, a breakaway test every 0.03 rad, harmonics up to order 100.
IDENTIFY_SMALL = {"sweep": {"velocity": 1.0, "revolutions": 0.1},
                  "breakaway": {"revolutions": 0.1, "spacing": 0.03},
                  "fit": {"max_order": 100}}


def test_configure_keeps_the_watchdog_and_refuses_a_nan_gain(board: tw.Board) -> None:
    settings = board.settings
    settings["watchdog_ms"] = 250
    board.settings = settings
    chosen = board.configure(tw.Model.of_plant(tw.Plant()), controller="fuzzy2")
    assert chosen["controller"] == "fuzzy2" and chosen["reason"]
    assert chosen["compliance_filter"] in ("none", "lag", "notch")
    before = board.settings
    assert before["watchdog_ms"] == 250
    assert before == chosen["settings"]
    bad = board.settings
    (tuning,) = bad["controller"].values()
    tuning["kp_max_ratio"] = float("nan")
    with pytest.raises(tw.BoardError, match="controller.kp_max_ratio"):
        board.settings = bad
    bad = board.settings
    bad["gain_limit"] = float("nan")
    with pytest.raises(tw.BoardError, match="settings.gain_limit"):
        board.settings = bad
    # A key the settings do not have is named, not ignored.
    bad = board.settings
    bad["controller"]["Fuzzy2"]["kp0"] = 1.0
    with pytest.raises(ValueError, match="settings.controller.Fuzzy2.kp0"):
        board.settings = bad
    assert board.settings == before
    assert board.status()["state"] == "idle"
    settings["watchdog_ms"] = 100
    board.settings = settings


def test_move_and_save(board: tw.Board) -> None:
    # From rest at 0 (the fixture's fresh table), with the board's settings in force.
    done = board.move(target_deg=0.5, window=0.5)
    assert done["end"] == "completed" and done["fault"] is None
    target = round(math.radians(0.5) / (2 * math.pi) * 200_000)
    assert done["target_counts"] == target
    # A 1745-count step ends within a few counts of its target (friction holds the rest).
    assert abs(done["final_error"]) <= 10
    assert done["ticks"] == 500 and isinstance(done["hash"], int)
    with pytest.raises(ValueError, match="target_deg"):
        board.move(target_deg=float("nan"))
    board.save()
    assert board.status()["state"] == "idle"


def test_simulate_logs_the_move(board: tw.Board, tmp_path: pathlib.Path) -> None:
    path = tmp_path / "move.mcap"
    t = tw.simulate(board, None, target=0.2, duration=0.3, seed=2, mcap=path)
    log = tw.read_mcap(path)
    assert len(log.moves) == 1 and len(log.samples["counts"]) == len(t) == 300
    assert list(log.samples["counts"]) == list(t.counts)


def test_an_error_in_progress_stops_the_table_between_moves(
        board: tw.Board, tmp_path: pathlib.Path) -> None:
    def stop(done: int, total: int) -> None:
        raise RuntimeError("stop here")

    path = tmp_path / "stopped.mcap"
    with pytest.raises(RuntimeError, match="stop here"):
        tw.run_table(board, targets_per_class=1, repeats=1, window=0.3, design="true",
                     progress=stop, mcap=path)
    # It stopped before the table's last move, and what ran is in a log with its footer.
    assert len(tw.read_mcap(path).moves) < 12
    # The board is idle, unfaulted, and takes the next job (a move placed at its start: the
    # table was left wherever the table's moves had taken it).
    status = board.status()
    assert status["state"] == "idle" and status["fault"] is None
    t = tw.simulate(board, None, target=0.2, duration=0.2)
    assert t.summary["end"] == "completed" and t.summary["checked"] is True


def test_a_real_board_refuses_simulator_commands() -> None:
    port = _testing.serve_board()
    with tw.Board(f"tcp:127.0.0.1:{port}") as real:
        assert real.info["capabilities"]["simulated"] is False
        with pytest.raises(tw.BoardError, match="selecting the simulated table.*real hardware"):
            real.select_plant("rigid", seed=1)
        assert real.plant is None
        assert "real hardware" in repr(real)
