"""Faults injected into a simulated move (``simulate(fault=...)``): every fault the
supervisor should catch is caught, at the latency the fault monitor states, the same as
``twinworm simulate --fault`` reports, and a bad fault is refused naming the argument."""

from __future__ import annotations

import math

import pytest

import pytwinworm as tw

from _cli import run as cli

TARGET = math.radians(90.0)
AT = 0.05  # s: during the move, the table turning fast
PERIOD = 1e-3


def _move(plant, fault, at=AT):
    return tw.simulate(plant, tw.Fuzzy2(), target=TARGET, fault=fault, fault_at=at)


@pytest.mark.parametrize("plant", ["rigid", "compliant"])
def test_a_healthy_move_under_the_supervisor_has_no_fault(plant):
    t = tw.simulate(tw.Plant(compliant=plant == "compliant"), tw.Fuzzy2(), target=TARGET)
    assert t.summary["fault"] is None


@pytest.mark.parametrize(
    "fault, cause",
    [
        ("read-error", "hardware: encoder read failed"),
        ("write-error", "hardware: actuator write failed"),
        ("nan-command", "hardware: torque command is not finite"),
        # At least `Model::least_caught_jump` (5 counts on the nominal rigid table): in its
        # tick, whatever the state.
        ("encoder-jump=5", "implausible: encoder jump"),
        ("encoder-jump=-5", "implausible: encoder jump"),
    ],
)
def test_faults_that_show_at_once_are_caught_in_their_tick(fault, cause):
    t = _move(tw.Plant(), fault)
    assert t.summary["fault"] == cause
    assert t.summary["fault_time"] == pytest.approx(AT, abs=1e-12)
    # From the fault on the loop commands zero.
    after = t.time >= AT
    assert (t.torque[after] == 0.0).all()


@pytest.mark.parametrize(
    "fault, cause, within",
    [
        # A command above the local breakaway level for 8 or 16 ticks must move the table.
        ("stuck-encoder", "implausible: no motion under torque", 16),
        ("reversed-motor", "implausible: motion against torque", 16),
        # Friction tripled: the table seizes under a torque that must move it.
        ("friction-jump=3", "implausible: no motion under torque", 16),
    ],
)
def test_the_monitor_catches_what_the_encoder_hides_within_its_windows(fault, cause, within):
    t = _move(tw.Plant(), fault)
    assert t.summary["fault"] == cause
    ticks = round((t.summary["fault_time"] - AT) / PERIOD)
    assert 0 <= ticks <= within, ticks


def test_on_the_compliant_drive_the_motor_encoder_catches_a_stuck_wheel_encoder():
    t = _move(tw.Plant(compliant=True), "stuck-encoder")
    assert t.summary["fault"] == "implausible: wheel and motor encoders disagree"
    assert t.summary["fault_time"] >= AT


def test_the_cli_reports_the_same_fault_at_the_same_tick():
    for fault in ["stuck-encoder", "reversed-motor", "encoder-jump=7"]:
        out = cli("simulate", "--fault", fault, "--fault-at", str(AT))
        line = next(l for l in out.splitlines() if l.startswith("fault "))
        tick = int(line.split(" at tick ")[1].split(",")[0])
        t = _move(tw.Plant(), fault)
        assert round(t.summary["fault_time"] / PERIOD) == tick, (fault, line)
        assert t.summary["fault"].split(": ", 1)[1] in line


@pytest.mark.parametrize(
    "fault, at, why",
    [
        ("frozen", AT, "unknown fault `frozen`"),
        ("encoder-jump", AT, "needs a value"),
        ("friction-jump=1e9", AT, "out of range"),
        (3, AT, "expected a fault name"),
        ("stuck-encoder", 2.0, "fault_at"),
        ("stuck-encoder", -1.0, "fault_at"),
        ("stuck-encoder", float("nan"), "fault_at"),
    ],
)
def test_a_bad_fault_is_refused_naming_the_argument(fault, at, why):
    with pytest.raises(ValueError, match="fault") as e:
        _move(tw.Plant(), fault, at)
    assert why in str(e.value)
