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
        # At least `Bounds::least_caught_jump` (5 counts on the nominal rigid table): in its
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
        # The 1.5 s move's last period is 1499: at 1.5 s nothing would be injected.
        ("read-error", 1.5, "0 to 1.499 s"),
        ("stuck-encoder", -1.0, "fault_at"),
        ("stuck-encoder", float("nan"), "fault_at"),
    ],
)
def test_a_bad_fault_is_refused_naming_the_argument(fault, at, why):
    with pytest.raises(ValueError, match="fault") as e:
        _move(tw.Plant(), fault, at)
    assert why in str(e.value)


def _closed_form(m):
    """The monitor's figures from its model's fields, by the equations of its docs."""
    q, t, j = m["rad_per_count"], m["period"], m["inertia"]
    k_lo, k_hi, delta = m["torque_gain_min"], m["torque_gain_max"], m["torque_resolution"]
    t_max, t_s = m["max_torque"], m["breakaway"]
    excursion = m["compliance_counts"] + m["noise_counts"]
    slack = 2.0 + 4.0 * excursion
    c = t * t / (j * q)
    widest = t_max - (k_lo * (t_max - delta) / k_hi - delta)
    jump = c * (widest + 2.0 * t_s) + 2.0 * slack
    reach = (t_max + t_s) / j * t * t / q
    per_curvature = lambda w: w * w * t * t / (4.0 * q)
    a1 = slack / per_curvature(16)
    curvatures = [slack / per_curvature(128), a1, 4.0 * a1, 16.0 * a1]
    levels = [(j * a + t_s + delta) / k_lo for a in curvatures]
    levels = [l if k_lo * l <= t_max else math.inf for l in levels]
    return jump, reach, levels


@pytest.mark.parametrize("compliant", [False, True])
def test_the_fault_monitor_s_figures_follow_from_its_model(compliant):
    plant = tw.Plant(compliant=compliant, encoder_noise=0.5)
    fm = plant.fault_monitor()
    m = fm["model"]
    assert m["inertia"] == plant.inertia
    assert m["noise_counts"] == pytest.approx(5 * 0.5)
    assert (m["compliance_counts"] > 0) == compliant
    jump, reach, levels = _closed_form(m)
    assert fm["jump_counts"] == pytest.approx(jump, rel=1e-9)
    assert fm["reach_counts"] == pytest.approx(reach, rel=1e-12)
    for name, level in zip(["L0", "L1", "L2", "L3"], levels):
        assert fm["levels"][name] == pytest.approx(level, rel=1e-9), name
    if compliant:
        c = fm["crosscheck"]
        assert c["wheel_counts_per_rev"] == plant.counts_per_rev
        assert c["span_counts"] > 0
    else:
        assert fm["crosscheck"] is None


def test_the_nominal_rigid_monitor_catches_every_jump_of_five_counts():
    fm = tw.Plant().fault_monitor()
    assert math.ceil(fm["jump_counts"]) == 5
    # ... and the stated latency holds on the simulator: a 5-count jump while the table
    # stands at its target.
    t = _move(tw.Plant(), "encoder-jump=5", at=1.2)
    assert t.summary["fault"] == "implausible: encoder jump"
    assert t.summary["fault_time"] == pytest.approx(1.2, abs=1e-12)
