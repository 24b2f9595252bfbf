"""One simulated move: :func:`simulate` and its :class:`Trace` of numpy arrays."""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any, Dict, Iterator, Optional, Sequence, Tuple, Union

import numpy as np

from . import _figures, _optional
from . import _pytwinworm as _native

Controller = Union["_native.PD", "_native.Fuzzy1", "_native.Fuzzy2", "_native.PDF"]

#: The per-tick columns of a :class:`Trace`, in order.
COLUMNS = (
    "time",
    "position",
    "omega",
    "counts",
    "error_counts",
    "error",
    "velocity",
    "torque",
    "torque_applied",
    "p",
    "d",
    "i",
    "kp",
    "kd",
    "delta_kp",
    "saturated",
    "faulted",
    "static_friction",
)

#: The per-tick columns of the compliant drive (``Plant(compliant=True)``), in order; ``None``
#: in the :class:`Trace` of the rigid wheel.
COMPLIANT_COLUMNS = ("rotor_angle", "worm_angle", "shaft_torque", "mesh_torque")


@dataclasses.dataclass(frozen=True, eq=False)
class Trace:
    """Every control period of one move, as numpy arrays of equal length (one per tick).

    Units are SI at the worm wheel. Per tick ``k`` (time ``k·T`` from the start of the move):

    - ``time`` (s), ``position`` (true angle, rad) and ``omega`` (true velocity, rad/s) at the
      encoder read; ``counts`` (encoder) and ``error_counts`` (target − counts);
    - what the controller computed: ``error`` (rad), ``velocity`` (its estimate, rad/s),
      ``torque`` (command, N·m), its terms ``p``, ``d``, ``i``, the gains ``kp`` (N·m/rad),
      ``kd`` (N·m·s/rad) and the fuzzy change ``delta_kp`` of this tick;
    - ``torque_applied`` (after the DAC and saturation), ``saturated``, ``faulted`` and the
      effective ``static_friction`` of the control worm (N·m);
    - on the compliant drive (``Plant(compliant=True)``, see :data:`COMPLIANT_COLUMNS`) also
      ``rotor_angle`` and ``worm_angle`` (rad at the wheel, beside the wheel's ``position``),
      the ``shaft_torque`` T₁ (rotor to worms, 0 while the clutch is in its dead band) and
      the ``mesh_torque`` T₂ (worms to wheel), N·m. These are ``None`` for the rigid wheel.
      There ``omega`` is the wheel's velocity, ``torque_applied`` the actuator's output
      without the amplifier offset and cogging, and ``static_friction`` the chain's whole
      static friction at the wheel angle (all shares, preload included) times the move's
      factor.

    The summary: ``target`` (rad), ``target_counts``, ``final_error`` (counts, at the end of
    the window), ``settling_time`` (s, ``None`` if never within ±1 count to the end),
    ``overshoot`` (counts), ``limit_cycle``, ``final_kp``, ``fault`` (``None`` or its cause)
    and ``variation`` (the per-move friction factor drawn).

    >>> t = tw.simulate(tw.Plant(), tw.Fuzzy2(), target=1.0, duration=0.5, seed=1)
    >>> time, y = t
    >>> t.summary["final_error"], len(time), time[1]
    (1, 500, 0.001)
    >>> info = t.step_info()
    >>> info["SteadyStateValue"] == y[-1], round(info["SettlingTime"], 3)
    (True, 0.077)
    >>> list(t.columns())[:4]
    ['time', 'position', 'omega', 'counts']
    >>> t.to_pandas().index.name
    'time'
    >>> [ax.get_ylabel() for ax in t.plot()]
    ['error, counts', 'Kp / Kp0']
    """

    time: np.ndarray
    position: np.ndarray
    omega: np.ndarray
    counts: np.ndarray
    error_counts: np.ndarray
    error: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray
    torque_applied: np.ndarray
    p: np.ndarray
    d: np.ndarray
    i: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    delta_kp: np.ndarray
    saturated: np.ndarray
    faulted: np.ndarray
    static_friction: np.ndarray
    summary: Dict[str, Any]
    plant: Union["_native.Plant", "_native.Board"]
    controller: Any
    target: float
    seed: int
    rotor_angle: Optional[np.ndarray] = None
    worm_angle: Optional[np.ndarray] = None
    shaft_torque: Optional[np.ndarray] = None
    mesh_torque: Optional[np.ndarray] = None

    @property
    def compliant(self) -> bool:
        """Whether the move ran on the compliant drive (the :data:`COMPLIANT_COLUMNS` are
        arrays, not ``None``)."""
        return self.rotor_angle is not None

    @property
    def final_error(self) -> int:
        """Final error, counts."""
        return int(self.summary["final_error"])

    @property
    def final_kp(self) -> float:
        """Proportional gain at the end of the move, N·m/rad."""
        return float(self.summary["final_kp"])

    @property
    def settling_time(self) -> Optional[float]:
        """First time from which ``|e| <= 1`` count held to the end, s (``None``: never)."""
        return self.summary["settling_time"]

    @property
    def limit_cycle(self) -> bool:
        """Whether the move ended in a limit cycle (see ``twinworm_control::run``)."""
        return bool(self.summary["limit_cycle"])

    def __len__(self) -> int:
        """Number of ticks (the length of every per-tick array)."""
        return len(self.time)

    def __iter__(self) -> Iterator[np.ndarray]:
        """``t, y = trace``, as python-control's ``TimeResponseData``: :attr:`time` (s) and
        :attr:`outputs` (counts); the named arrays stay on the trace."""
        return iter((self.time, self.outputs))

    @property
    def outputs(self) -> np.ndarray:
        """The move as a step response: the encoder position relative to where the move
        started, ``counts − counts[0]`` (counts, float). It rises from 0 to about the step
        (``step`` of :func:`simulate`, 1° ≈ 556 counts at 200 000 counts/rev)."""
        counts = np.asarray(self.counts, dtype=float)
        return counts - counts[0] if len(counts) else counts

    @property
    def inputs(self) -> np.ndarray:
        """The input of the plant: the torque applied at the wheel, N·m."""
        return self.torque_applied

    def step_info(self, final_output: Optional[float] = None,
                  SettlingTimeThreshold: float = 0.02,
                  RiseTimeLimits: Tuple[float, float] = (0.1, 0.9)) -> Dict[str, float]:
        """Step-response figures of :attr:`outputs` over :attr:`time`, under python-control's
        names and definitions (``control.step_info(y, T=t)`` gives the same):

        - ``RiseTime`` (s): from the first sample at ``RiseTimeLimits[0]`` of the final
          value to the first at ``RiseTimeLimits[1]``;
        - ``SettlingTime`` (s, from the move's start): the first time after which ``y``
          stays within ``SettlingTimeThreshold`` (relative) of the final value;
        - ``SettlingMin``, ``SettlingMax`` (counts): the extremes after the rise, the final
          value included;
        - ``Overshoot``, ``Undershoot`` (percent of the final value);
        - ``Peak`` (counts, of ``|y|``) and ``PeakTime`` (s);
        - ``SteadyStateValue`` (counts): ``final_output``, default the last sample.

        With a final value of 0 or not finite (the wheel never moved), the rise, settling,
        overshoot and undershoot figures are NaN.
        """
        return step_info(self.time, self.outputs, final_output=final_output,
                         SettlingTimeThreshold=SettlingTimeThreshold,
                         RiseTimeLimits=RiseTimeLimits)

    def plot(self, ax: Any = None) -> Any:
        """The error in counts and ``Kp/Kp0`` over time (:func:`pytwinworm.plot.response`)
        on two matplotlib axes, ``ax`` (a pair) if given; returns the two axes."""
        fig = _figures.draw("response", self, ax=ax)
        return list(ax) if ax is not None else fig.axes[:2]

    def _summary_rows(self) -> Sequence[Tuple[str, str]]:
        s = self.summary
        settle = "never" if s["settling_time"] is None else f"{s['settling_time']:.4f} s"
        return (
            ("controller", str(self.controller.kind)),
            ("plant", "compliant drive" if self.compliant else "rigid wheel"),
            ("ticks", str(len(self))),
            ("target", f"{self.target:.6f} rad ({s['target_counts']} counts)"),
            ("final error", f"{s['final_error']} counts"),
            ("settling (±1 count)", settle),
            ("overshoot", f"{s['overshoot']} counts"),
            ("final Kp", f"{s['final_kp']:.1f} N·m/rad"),
            ("limit cycle", str(s["limit_cycle"])),
            ("fault", str(s["fault"])),
        )

    def _repr_markdown_(self) -> str:
        lines = ["| move | |", "|---|---|"]
        lines += [f"| {k} | {v} |" for k, v in self._summary_rows()]
        return "\n".join(lines) + "\n"

    def _repr_html_(self) -> str:
        import html

        rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
                       for k, v in self._summary_rows())
        return f"<table><caption>Trace</caption><tbody>{rows}</tbody></table>"

    def columns(self) -> Dict[str, np.ndarray]:
        """The per-tick arrays by name (with the :data:`COMPLIANT_COLUMNS` on the compliant
        drive)."""
        names = COLUMNS + (COMPLIANT_COLUMNS if self.compliant else ())
        return {name: getattr(self, name) for name in names}

    def to_pandas(self) -> Any:
        """The per-tick columns as a ``pandas.DataFrame`` indexed by ``time`` (extra
        ``pandas``); the summary is in ``DataFrame.attrs``."""
        pd = _optional.pandas()
        cols = self.columns()
        frame = pd.DataFrame({k: v for k, v in cols.items() if k != "time"},
                             index=pd.Index(cols["time"], name="time"))
        frame.attrs.update(self.summary)
        frame.attrs["controller"] = self.controller.kind
        return frame

    def __repr__(self) -> str:
        s = self.summary
        plant = ", compliant" if self.compliant else ""
        return (
            f"Trace({self.controller.kind}{plant}, {len(self)} ticks, target={self.target:.6f} rad "
            f"({s['target_counts']} counts), final_error={s['final_error']} counts, "
            f"final_kp={s['final_kp']:.1f}, limit_cycle={s['limit_cycle']}, fault={s['fault']})"
        )


def step_info(time: Any, y: Any, final_output: Optional[float] = None,
              SettlingTimeThreshold: float = 0.02,
              RiseTimeLimits: Tuple[float, float] = (0.1, 0.9)) -> Dict[str, float]:
    """Step-response figures of the samples ``y`` at times ``time`` (any units; for a
    :class:`Trace` counts and seconds, see :meth:`Trace.step_info`) under python-control's
    key names and definitions. ``y`` is taken to start from 0.

    Raises:
        ValueError: ``time`` and ``y`` are not 1-D of one length >= 1.

    >>> info = step_info([0.0, 1.0, 2.0, 3.0, 4.0], [0.0, 0.5, 1.2, 1.0, 1.0])
    >>> round(info["Overshoot"], 9), info["Peak"], info["PeakTime"], info["SteadyStateValue"]
    (20.0, 1.2, 2.0, 1.0)
    """
    t = np.asarray(time, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or y.shape != t.shape or len(t) == 0:
        raise ValueError(f"time, y: expected 1-D arrays of one length >= 1, got shapes "
                         f"{t.shape} and {y.shape}")
    lo, hi = RiseTimeLimits
    final = float(y[-1]) if final_output is None else float(final_output)
    nan = float("nan")
    peak_index = int(np.argmax(np.abs(y)))
    out = {"RiseTime": nan, "SettlingTime": nan, "SettlingMin": nan, "SettlingMax": nan,
           "Overshoot": nan, "Undershoot": nan, "Peak": float(abs(y[peak_index])),
           "PeakTime": float(t[peak_index]), "SteadyStateValue": final}
    if final == 0.0 or not math.isfinite(final):
        return out
    sign = math.copysign(1.0, final)
    signed = sign * y
    # First samples at or past the lower and upper fractions of the final value.
    reached_lo = np.flatnonzero(signed >= sign * lo * final)
    reached_hi = np.flatnonzero(signed >= sign * hi * final)
    if len(reached_lo) == 0 or len(reached_hi) == 0:
        return out
    i_lo, i_hi = int(reached_lo[0]), int(reached_hi[0])
    out["RiseTime"] = float(t[i_hi] - t[i_lo])
    # Settled from the sample after the last one outside the band.
    outside = np.flatnonzero(np.abs(y / final - 1.0) >= SettlingTimeThreshold)
    settled = 0 if len(outside) == 0 else int(outside[-1]) + 1
    if settled < len(t):
        out["SettlingTime"] = float(t[settled])
    tail = y[i_hi:]
    out["SettlingMin"] = float(min(tail.min(), final))
    out["SettlingMax"] = float(max(tail.max(), final))
    excess = abs(signed.max()) - abs(final)
    out["Overshoot"] = float(abs(100.0 * excess / final)) if excess > 0 else 0.0
    lowest = float(y[int(np.argmin(signed))])
    out["Undershoot"] = float(-100.0 * lowest / final) if sign * lowest < 0 else 0.0
    return out


def simulate(
    plant: Union["_native.Plant", "_native.Board"],
    controller: Optional[Controller],
    target: float,
    duration: float = 1.5,
    seed: int = 1,
    *,
    step: float = math.pi / 180.0,
    start: Optional[float] = None,
    mcap: Optional[Union[str, "os.PathLike[str]"]] = None,
    fault: Optional[str] = None,
    fault_at: float = 0.1,
) -> Trace:
    """Simulates one move of ``controller`` on ``plant`` and records every tick.

    The move is the Table 1 one: a fresh plant seeded with ``seed``, at rest ``step`` rad
    (default 1°) before ``target`` (rad, rounded to a count), or at ``start`` if given, a new
    per-move friction variation, then ``duration`` s of control. The trajectory equals the
    Rust ``twinworm_lab::experiment::run_move`` bit for bit (on ``Plant(compliant=True)``,
    its move with ``Protocol.plant = PlantModel::Compliant(drive)``, ``Move::drive``;
    the trace then also has the :data:`COMPLIANT_COLUMNS`). The GIL is released.
    With ``mcap``, the move is also logged to that MCAP file (see :func:`read_mcap`).

    The loop runs under the laboratory's supervisor, as ``twinworm simulate`` and
    :func:`run_table` do: limits, the model-based fault monitor on the plant's bounds and,
    on the compliant drive, the cross-check of the wheel encoder against the motor's.
    ``fault`` injects one fault ``fault_at`` s into the move, to see what it makes of it:
    ``"stuck-encoder"``, ``"reversed-motor"``, ``"encoder-jump=N"`` (counts),
    ``"read-error"``, ``"write-error"``, ``"nan-command"`` or ``"friction-jump=X"`` (a
    factor). The trace's ``summary["fault"]`` and ``summary["fault_time"]`` say what was
    caught and when; from then on the loop commands zero.

    >>> t = tw.simulate(tw.Plant(), tw.Fuzzy2(), target=1.0, fault="stuck-encoder", fault_at=0.05)
    >>> t.summary["fault"], round(t.summary["fault_time"] - 0.05, 3)
    ('implausible: no motion under torque', 0.008)

    >>> import pytwinworm as tw
    >>> t = tw.simulate(tw.Plant(), tw.Fuzzy2(), target=1.0, duration=0.5, seed=3)
    >>> len(t), t.time[1]
    (500, 0.001)

    On a :class:`pytwinworm.Board` the board runs the move: ``controller`` (in the board's
    ``f32``, for this move only; ``None``: the one configured) under the board's supervisor,
    the table placed at the start (a simulated board's, seeded with ``seed``) or positioned
    there (a real one's). When the host put a simulated board on its table
    (:meth:`Board.select_plant`) the move is checked bit for bit against the same move in
    this process (``summary["checked"]``; a difference raises ``BoardError``). The trace's
    controller terms are replayed from the board's readings; what a board cannot measure
    (``omega``, ``torque_applied``, ``static_friction``) is NaN; ``summary["hash"]`` is the
    trajectory hash and ``summary["end"]`` how the job ended; ``fault`` is refused.

    Raises:
        ValueError: naming the argument (non-finite target, duration <= 0, an unknown fault,
            ``fault_at`` outside the move, ...).
        OSError: the MCAP log cannot be written.
        BoardError: on a board, the board or its link failed (what was happening named).
    """
    on_board = isinstance(plant, _native.Board)
    if controller is None and not on_board:
        raise ValueError("controller: expected PD, Fuzzy1, Fuzzy2 or PDF, got None "
                         "(None runs a board's configured controller)")
    cols = _native.simulate_columns(plant, controller, target, duration, seed, step=step,
                                    start=start,
                                    mcap=None if mcap is None else os.fspath(mcap),
                                    fault=fault,
                                    fault_at=fault_at)
    summary = cols.pop("summary")
    summary["target"] = float(target)
    if on_board:
        # The board says which controller ran and on which table (None: unknown).
        cols.pop("plant", None)
        controller = cols.pop("controller")
    return Trace(**cols, summary=summary, plant=plant, controller=controller,
                 target=float(target), seed=int(seed))
