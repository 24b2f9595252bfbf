"""Figures (extra ``plot``, matplotlib): the fuzzy surface, a move's response with Kp over
time (the paper's Fig. 2 and Fig. 4), a move on the compliant drive (wheel, worm and rotor
against the target, the spring torques), the friction profile, Table 1 as bars, the sweep of
Table 1 (:func:`pytwinworm.sweep_paper`) against the paper's figures.

Every function draws into ``ax`` (or a new figure) and returns the ``Figure``, except
:func:`sweep_heatmap`, which returns its axes (as the ``plot()`` methods of
:class:`pytwinworm.Table` and :class:`pytwinworm.Trace` do).

This module is the top of the package: it imports the data classes it draws, and none of
them imports it. ``Table.plot()`` and ``Trace.plot()`` reach :func:`table_bars` and
:func:`response` through the names registered below (``pytwinworm._figures``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _figures, _optional
from . import _pytwinworm as _native
from .experiment import Table
from .fuzzy import paper_two_input
from .sensitivity import paper_untuned, rows_of
from .sim import Trace
from .vocabulary import CLASSES, CONTROLLERS, choose

if TYPE_CHECKING:
    from .fuzzy import Mamdani

__all__ = ["fuzzy_surface", "memberships", "response", "compliant_response", "friction_profile",
           "table_bars", "sweep_figure", "sweep_heatmap"]

_LABELS = {"pd": "PD", "fuzzy1": "fuzzy (1 input)", "fuzzy2": "fuzzy (2 inputs)",
           "pdf": "PDF"}


def _axes(ax: Any, nrows: int = 1, **kw: Any) -> Any:
    plt = _optional.pyplot()
    if ax is not None:
        return ax.figure, ax
    fig, axes = plt.subplots(nrows, 1, **kw)
    return fig, axes


def fuzzy_surface(system: Optional[Mamdani] = None, n: int = 201, ax: Any = None) -> Any:
    """The output of a two-input system over its input universes (default: the paper's
    rules), as a colour map; white where no rule fires (``no_rule=None``).

    >>> fig = fuzzy_surface(n=21)
    >>> fig.axes[0].get_xlabel()
    'velocity'
    """
    system = system or paper_two_input()
    if len(system.input_names) != 2:
        raise ValueError(f"system: expected two inputs, got {len(system.input_names)}")
    (na, (alo, ahi), _), (nb, (blo, bhi), _) = system.inputs
    a = np.linspace(alo, ahi, n)
    b = np.linspace(blo, bhi, n)
    A, B = np.meshgrid(a, b, indexing="ij")
    Z = system.evaluate_many(A, B)
    fig, ax = _axes(ax, figsize=(6.4, 4.8))
    out_name, (olo, ohi), _ = system.output
    mesh = ax.pcolormesh(B, A, np.ma.masked_invalid(Z), shading="auto", cmap="viridis",
                         vmin=olo, vmax=ohi)
    fig.colorbar(mesh, ax=ax, label=out_name)
    ax.set_xlabel(nb)
    ax.set_ylabel(na)
    ax.set_title(f"{out_name} = f({na}, {nb}), {system.defuzzifier}")
    return fig


def memberships(system: Optional[Mamdani] = None, n: int = 401) -> Any:
    """The membership functions of every input and the output, one panel each.

    >>> fig = memberships(tw.fuzzy.paper_two_input(), n=51)
    >>> len(fig.axes)
    3
    """
    plt = _optional.pyplot()
    system = system or paper_two_input()
    variables = list(system.inputs) + [system.output]
    fig, axes = plt.subplots(len(variables), 1, figsize=(6.4, 1.9 * len(variables)),
                             squeeze=False)
    for ax, (name, (lo, hi), terms) in zip(axes[:, 0], variables):
        x = np.linspace(lo, hi, n)
        for term in terms:
            ax.plot(x, system.membership(name, term, x), label=term)
        ax.set_ylabel(name)
        ax.set_ylim(-0.05, 1.05)
        ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize="small")
    fig.tight_layout()
    return fig


def response(traces: Union[Trace, Sequence[Trace]], labels: Optional[Sequence[str]] = None,
             ax: Any = None) -> Any:
    """A move's response: the error in counts over time, and ``Kp`` over time in units of
    ``Kp0`` (the paper's Fig. 2 and Fig. 4), one line per trace.

    >>> traces = [tw.simulate(tw.Plant(), c, target=1.0, duration=0.3, seed=1)
    ...           for c in (tw.PD(), tw.Fuzzy2())]
    >>> fig = response(traces, labels=["PD", "fuzzy2"])
    >>> len(fig.axes)
    2
    """
    plt = _optional.pyplot()
    if isinstance(traces, Trace):
        traces = [traces]
    if ax is None:
        fig, (ax_e, ax_k) = plt.subplots(2, 1, sharex=True, figsize=(7.0, 5.6))
    else:
        ax_e, ax_k = ax
        fig = ax_e.figure
    for k, t in enumerate(traces):
        label = labels[k] if labels else _LABELS.get(t.controller.kind, t.controller.kind)
        ax_e.plot(t.time, t.error_counts, label=f"{label}: final {t.final_error} counts")
        kp0 = t.controller.kp0
        if kp0:
            ax_k.plot(t.time, t.kp / kp0, label=label)
    ax_e.axhline(0.0, color="0.5", lw=0.8)
    ax_e.set_ylabel("error, counts")
    ymax = max(30.0, max(float(np.abs(t.error_counts[len(t) // 10:]).max(initial=0))
                         for t in traces) * 1.2)
    ax_e.set_ylim(-ymax, ymax)
    ax_e.legend(fontsize="small")
    ax_k.set_ylabel("Kp / Kp0")
    ax_k.set_xlabel("time, s")
    ax_k.legend(fontsize="small")
    t0 = traces[0]
    ax_e.set_title(f"move to {math.degrees(t0.target):.3f}° ({t0.summary['target_counts']} "
                   f"counts), 1 count = 6.48\"")
    fig.tight_layout()
    return fig


def compliant_response(trace: Trace, ax: Any = None) -> Any:
    """A move on the compliant drive (a :class:`Trace` of ``Plant(compliant=True)``): above,
    the angle errors of the wheel (what the encoder reads), the worm group and the rotor
    against the target, in counts; below, the spring torques, shaft ``T₁`` (rotor to worms,
    zero while the clutch is in its dead band) and mesh ``T₂`` (worms to wheel), with the
    actuator's torque, N·m. ``ax``: a pair of axes to draw into.

    Raises:
        ValueError: the trace is of the rigid wheel (it has no rotor or springs).

    >>> t = tw.simulate(tw.Plant(compliant=True), tw.Fuzzy2(), target=1.0, duration=0.3, seed=1)
    >>> fig = compliant_response(t)
    >>> len(fig.axes)
    2
    """
    if not isinstance(trace, Trace) or not trace.compliant:
        raise ValueError("trace: expected a Trace of the compliant drive "
                         "(simulate(Plant(compliant=True), ...))")
    plt = _optional.pyplot()
    if ax is None:
        fig, (ax_e, ax_t) = plt.subplots(2, 1, sharex=True, figsize=(7.0, 5.6))
    else:
        ax_e, ax_t = ax
        fig = ax_e.figure
    q = trace.plant.rad_per_count
    target = trace.summary["target_counts"] * q
    t = trace.time
    for angle, label, style in ((trace.position, "wheel (encoder)", {}),
                                (trace.worm_angle, "worm group", {"lw": 0.9}),
                                (trace.rotor_angle, "rotor", {"ls": "--", "lw": 0.9})):
        ax_e.plot(t, (target - angle) / q, label=label, **style)
    ax_e.axhline(0.0, color="0.5", lw=0.8)
    ax_e.set_ylabel("target − angle, counts")
    tail = np.concatenate([(target - a[len(trace) // 10:]) / q
                           for a in (trace.position, trace.rotor_angle)])
    ymax = max(30.0, float(np.abs(tail).max(initial=0)) * 1.2)
    ax_e.set_ylim(-ymax, ymax)
    ax_e.legend(fontsize="small")
    ax_t.plot(t, trace.torque_applied, color="0.6", lw=0.8, label="actuator")
    ax_t.plot(t, trace.shaft_torque, label="shaft T₁ (rotor → worms)")
    ax_t.plot(t, trace.mesh_torque, label="mesh T₂ (worms → wheel)", lw=0.9)
    ax_t.axhline(0.0, color="0.5", lw=0.8)
    ax_t.set_ylabel("torque, N·m")
    ax_t.set_xlabel("time, s")
    ax_t.legend(fontsize="small")
    label = _LABELS.get(trace.controller.kind, trace.controller.kind)
    ax_e.set_title(f"{label}, compliant drive: to {math.degrees(target):.3f}°, "
                   f"final error {trace.final_error} counts", fontsize="medium")
    fig.tight_layout()
    return fig


def friction_profile(plant: Optional["_native.Plant"] = None, span: Optional[Sequence[float]] = None,
                     n: int = 4000, targets: int = 0, ax: Any = None) -> Any:
    """Static and dynamic friction over the wheel angle ``span`` (rad; default three tooth
    pitches from 1 rad, ``(0, 2π)`` for the whole revolution). With ``targets > 0`` the
    friction-increase and -decrease targets of Table 1 inside the span are marked.

    >>> fig = friction_profile(tw.Plant(), span=(0.0, 0.2))
    >>> fig.axes[0].get_xlabel()
    'wheel angle, °'
    """
    plant = plant or _native.Plant()
    if span is None:
        pitch = 2 * math.pi / plant.teeth
        span = (1.0, 1.0 + 3 * pitch)
    lo, hi = float(span[0]), float(span[1])
    theta = np.linspace(lo, hi, n)
    fig, ax = _axes(ax, figsize=(7.0, 4.0))
    x = np.degrees(theta)
    ax.plot(x, plant.static_friction(theta, "A"), label="static, worm A")
    ax.plot(x, plant.dynamic_friction(theta, "A"), label="dynamic, worm A", ls="--")
    ax.plot(x, plant.static_friction(theta, "B"), label="static, worm B", alpha=0.6)
    if targets:
        for cls, marker in (("friction-increase", "^"), ("friction-decrease", "v")):
            t = np.array(plant.class_targets(cls, targets))
            t = t[(t >= lo) & (t <= hi)]
            ax.plot(np.degrees(t), plant.static_friction(t, "A"), marker, ls="", label=cls)
    ax.set_xlabel("wheel angle, °")
    ax.set_ylabel("friction torque, N·m")
    ax.set_title("friction profile (preload included, no per-move variation)")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig


def table_bars(table: Table, ax: Any = None) -> Any:
    """Table 1 as bars: |average| and average deviation (counts) per class and controller,
    the paper's fuzzy and PDF figures as hatched bars beside them.

    >>> table = tw.run_table(targets_per_class=1, repeats=1, seed=1, design=None)
    >>> fig = table_bars(table)
    >>> len(fig.axes)
    2
    """
    plt = _optional.pyplot()
    if ax is None:
        fig, (ax_a, ax_d) = plt.subplots(1, 2, figsize=(11.0, 4.2))
    else:
        ax_a, ax_d = ax
        fig = ax_a.figure
    paper = {(r["class"], r["controller"]): r for r in Table.paper()}
    series = [(c, False) for c in CONTROLLERS] + [("fuzzy2", True), ("pdf", True)]
    width = 0.8 / len(series)
    x = np.arange(len(CLASSES))
    for axis, key, title in ((ax_a, "mean", "|average|, counts"),
                             (ax_d, "average_deviation", "average deviation, counts")):
        for k, (ctrl, is_paper) in enumerate(series):
            values = []
            for cls in CLASSES:
                row = paper.get((cls, ctrl)) if is_paper else table.get(cls, ctrl)
                values.append(abs(row[key]) if row else np.nan)
            label = ("paper " if is_paper else "") + _LABELS[ctrl]
            axis.bar(x + (k - (len(series) - 1) / 2) * width, values, width, label=label,
                     hatch="//" if is_paper else None, alpha=0.6 if is_paper else 1.0)
        axis.set_xticks(x)
        axis.set_xticklabels(CLASSES)
        axis.set_title(title)
    ax_a.legend(fontsize="small")
    fig.suptitle(f"Table 1, simulated ({table.protocol['targets_per_class']} targets x "
                 f"{table.protocol['repeats']} moves per class) and the paper's")
    fig.tight_layout()
    return fig


def sweep_figure(rows: Any, ncols: int = 3) -> Any:
    """The sweep of Table 1 (the rows of :func:`pytwinworm.sweep_paper`, a DataFrame or the
    list): one panel per swept axis, PDF's seed-mean average in the two untuned classes
    (friction decrease, random) against the axis value, the seed range as error bars, the
    paper's PDF (−13.3, −17.0 counts) as dashed lines of the same colours, and fuzzy2's
    averages beside as thin dotted lines. One y scale for all panels, so they compare.

    Raises:
        ValueError: no rows.

    >>> rows = tw.sweep_paper("dead-band", targets_per_class=1, repeats=1, seeds=1, steps=2)
    >>> fig = sweep_figure(rows)
    >>> len(fig.axes)
    1
    """
    plt = _optional.pyplot()
    rows = rows_of(rows)
    if not rows:
        raise ValueError("rows: expected the rows of sweep_paper(), got none")
    order: List[str] = []
    for r in rows:
        if r["axis"] not in order:
            order.append(r["axis"])
    labels: Dict[str, str] = {a["name"]: a["label"] for a in _native.sweep_axes()}
    paper = paper_untuned()
    n = len(order)
    ncols = max(1, min(ncols, n))
    nrows = -(-n // ncols)
    fig, grid = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.4 * nrows + 0.6),
                             squeeze=False, sharey=True)
    panels = list(grid.ravel())
    for extra in panels[n:]:
        fig.delaxes(extra)
    colors = {"dec": "tab:blue", "rnd": "tab:red"}
    names = {"dec": "friction decrease", "rnd": "random"}
    for ax, axis in zip(panels, order):
        mine = sorted((r for r in rows if r["axis"] == axis), key=lambda r: r["value"])
        x = np.array([r["value"] for r in mine], dtype=float)
        for cls in ("dec", "rnd"):
            c = colors[cls]
            y = np.array([r[f"pdf_{cls}_mean"] for r in mine], dtype=float)
            lo = y - np.array([r.get(f"pdf_{cls}_mean_min", r[f"pdf_{cls}_mean"]) for r in mine])
            hi = np.array([r.get(f"pdf_{cls}_mean_max", r[f"pdf_{cls}_mean"]) for r in mine]) - y
            ax.errorbar(x, y, yerr=[lo, hi], color=c, marker="o", ms=3, capsize=2,
                        label=f"PDF, {names[cls]}")
            ax.plot(x, [r[f"fuzzy2_{cls}_mean"] for r in mine], color=c, ls=":", lw=1.0,
                    marker=".", label=f"fuzzy2, {names[cls]}")
            avg, _dev = paper[cls]
            ax.axhline(avg, color=c, ls="--", lw=1.0, label=f"paper PDF, {names[cls]} ({avg:g})")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_title(labels.get(axis, axis), fontsize="small")
        ax.set_xlabel(axis)
        ax.grid(alpha=0.3)
    for ax in panels[:n:ncols]:
        ax.set_ylabel("average final error, counts")
    handles, legend_labels = panels[0].get_legend_handles_labels()
    fig.legend(handles, legend_labels, loc="lower center", ncol=3, fontsize="small")
    seeds = rows[0].get("seeds")
    fig.suptitle("Table 1 swept: PDF's untuned-class average against the paper's"
                 + (f" (mean of {seeds} seeds, bars: seed range)" if seeds else ""),
                 fontsize="medium")
    fig.tight_layout(rect=(0, 0.1 if nrows == 1 else 0.06, 1, 1))
    return fig


def sweep_heatmap(frame: Any, x: str, y: str, metric: str = "mean_abs", *,
                  controller: str = "fuzzy2", position_class: str = "random",
                  ax: Any = None) -> Any:
    """A heat map of one statistic of a design sweep (the frame of :func:`pytwinworm.sweep`)
    over two design axes: ``x`` and ``y`` are design keys (``"fuzzy2.gain_step"``,
    ``"pdf.pole"``, ...), ``metric`` a column (default ``mean_abs``, counts), for one
    ``controller`` and ``position_class``. Each cell is annotated with its value (``n/a`` where
    it is NaN, e.g. no move settled); designs that share an ``(x, y)`` are averaged. Returns the matplotlib axes (``ax`` if given).

    Raises:
        ValueError: a column or a (controller, class) the frame does not have.

    >>> frame = tw.sweep(tw.grid({"fuzzy2.gain_step": [0.02, 0.05], "fuzzy2.error_scale_counts": [10.0, 20.0]}),
    ...                  progress=False, targets_per_class=1, repeats=1, design="true")
    >>> ax = sweep_heatmap(frame, "fuzzy2.gain_step", "fuzzy2.error_scale_counts", "mean_settling",
    ...                    controller="fuzzy2", position_class="random")
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('fuzzy2.gain_step', 'fuzzy2.error_scale_counts')
    """
    plt = _optional.pyplot()
    controller = choose("controller", controller, CONTROLLERS)
    position_class = choose("position_class", position_class, CLASSES)
    for column in (x, y, metric):
        if column not in frame.columns:
            raise ValueError(f"{column!r}: not a column of the sweep "
                             f"(columns: {', '.join(map(str, frame.columns))})")
    rows = frame[(frame["controller"] == controller) & (frame["class"] == position_class)]
    if rows.empty:
        raise ValueError(f"controller={controller!r}, position_class={position_class!r}: "
                         "no rows in the sweep")
    cells = rows.pivot_table(index=y, columns=x, values=metric, aggfunc="mean")
    if ax is None:
        _fig, ax = plt.subplots(figsize=(1.1 * cells.shape[1] + 3.0, 0.8 * cells.shape[0] + 2.0))
    values = cells.to_numpy(dtype=float)
    image = ax.imshow(values, origin="lower", aspect="auto", cmap="viridis")
    ax.set_xticks(range(cells.shape[1]))
    ax.set_xticklabels([f"{v:g}" for v in cells.columns])
    ax.set_yticks(range(cells.shape[0]))
    ax.set_yticklabels([f"{v:g}" for v in cells.index])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    finite = values[np.isfinite(values)]
    middle = float(finite.mean()) if finite.size else 0.0
    for (i, j), v in np.ndenumerate(values):
        # NaN: the statistic does not exist there (e.g. no move settled in the window).
        text, color = (f"{v:.2f}", "black" if v > middle else "white") if np.isfinite(v) \
            else ("n/a", "0.4")
        ax.text(j, i, text, ha="center", va="center", fontsize="small", color=color)
    ax.figure.colorbar(image, ax=ax, label=metric)
    ax.set_title(f"{_LABELS.get(controller, controller)}, {position_class}: {metric}",
                 fontsize="medium")
    return ax


_figures.register("table_bars", table_bars)
_figures.register("response", response)
