"""``python -m pytwinworm report OUTDIR``: the figures as PNG and a markdown page."""

from __future__ import annotations

import math
import os
from typing import Any, Dict, List, Optional, Sequence

from . import _optional, plot
from . import _pytwinworm as _native
from ._pytwinworm import PD, PDF, Fuzzy1, Fuzzy2, Plant
from .experiment import run_table
from .fuzzy import paper_two_input
from .sim import simulate
from .sensitivity import paper_untuned, rows_of, sweep_paper
from .vocabulary import CLASSES

#: The files the report writes, with what each shows.
FILES = {
    "surface.png": "the paper's two-input rule surface δKp(error, velocity), exact centroid",
    "memberships.png": "the membership functions of the two-input rule base",
    "response.png": "one move to a friction-increase position: error and Kp/Kp0 over time "
                    "(the paper's Fig. 2 and Fig. 4)",
    "compliant.png": "the same move of the two-input fuzzy controller on the compliant drive "
                     "(Plant(compliant=True)): wheel, worm and rotor against the target, "
                     "shaft and mesh torques",
    "friction.png": "the position-dependent friction profile over one revolution and around "
                    "the move's target, Table 1 targets marked",
    "table1.png": "Table 1 as bars beside the paper's figures",
    "sweep.png": "the sweep of Table 1: PDF's untuned-class average against PDF's pole "
                 "(fixed), the mesh stiffness, the dead band and T_d/T_s, the paper's "
                 "−13.3 / −17.0 dashed, fuzzy2's averages dotted",
}

#: The report's sweep: that of ``twinworm sweep`` (4 targets x 4 moves per class, 3 seeds, 5
#: values per non-pole axis, 111 points: 3–7 s on 2 cores); ``--sweep-seeds`` and
#: ``--sweep-steps`` of ``python -m pytwinworm report`` make it shorter.
SWEEP = {"targets_per_class": 4, "repeats": 4, "seeds": 3, "steps": 5, "span": 0.3}

_AXIS_NAMES = {"pole-rigid": "PDF's pole (fixed, rigid wheel)",
               "pole-compliant": "PDF's pole (fixed, compliant drive)",
               "mesh-stiffness": "the mesh stiffness k2", "dead-band": "the dead band 2b",
               "dynamic-ratio": "T_d/T_s"}


def _value(axis: str, v: float) -> str:
    if axis.startswith("pole"):
        return f"{v:.0f} rad/s"
    if axis == "mesh-stiffness":
        return f"{v / 1e6:.3g}e6 N·m/rad"
    if axis == "dead-band":
        return f"{v:.2f} counts"
    return f"{v:.2f}"


def sweep_markdown(sweep: Any) -> str:
    """The rows of :func:`pytwinworm.sweep_paper` as a GitHub markdown table: per axis value
    PDF's pole, fuzzy2's and PDF's seed-mean average / avg deviation per class (counts), the
    untuned classes where PDF lands in the paper's ranges, the paper's verdicts and the rms
    distance from the paper; the paper's own row on top."""
    rows = rows_of(sweep)
    head = ("| axis | value | PDF pole | fz2 inc | fz2 dec | fz2 rnd | PDF inc | PDF dec "
            "| PDF rnd | in paper range | PDF best tuned | fz2 better else | rms |")
    lines = [head, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    paper: Dict[str, Sequence[float]] = {}
    for cls, (fd, fm), (pdv, pm) in _native.paper_table():
        paper[cls] = (fm, fd, pm, pdv)
    cells = [f"{paper[c][0]:.1f} / {paper[c][1]:.2f}" for c in CLASSES]
    cells += [f"{paper[c][2]:.1f} / {paper[c][3]:.2f}" for c in CLASSES]
    lines.append("| paper | – | – | " + " | ".join(cells) + " | 2/2 | 2/2 | 4/4 | 0.00 |")
    for r in rows:
        cells = [f"{r[f'{k}_{c}_mean']:.1f} / {r[f'{k}_{c}_avg_dev']:.2f}"
                 for k in ("fuzzy2", "pdf") for c in ("inc", "dec", "rnd")]
        t = r["tables"]
        lines.append(
            f"| {r['axis']} | {_value(r['axis'], r['value'])} | {r['pdf_pole']:.0f} | "
            + " | ".join(cells)
            + f" | {r['pdf_in_range_mean']}/2 | {r['pdf_best_where_tuned']}/{2 * t} | "
            f"{r['fuzzy_better_elsewhere']}/{4 * t} | {r['rms_distance']:.2f} |")
    return "\n".join(lines) + "\n"


def sweep_findings(sweep: Any) -> str:
    """What the sweep shows, in a few sentences computed from its rows: the range of PDF's
    untuned-class averages against the paper's, the values where they land in the paper's
    range, the axis value closest to the paper, the axis that moves them most, and how often
    the paper's verdicts hold."""
    rows = rows_of(sweep)
    if not rows:
        return "The sweep has no rows."
    paper = paper_untuned()
    untuned = [r[f"pdf_{c}_mean"] for r in rows for c in ("dec", "rnd")]
    n = len(rows)
    inside = [r for r in rows if r["pdf_in_range_mean"] == 2]
    best = min(rows, key=lambda r: r["rms_distance"])
    spans = {}
    for r in rows:
        lo, hi = spans.get(r["axis"], (math.inf, -math.inf))
        m = min(r["pdf_dec_mean"], r["pdf_rnd_mean"])
        M = max(r["pdf_dec_mean"], r["pdf_rnd_mean"])
        spans[r["axis"]] = (min(lo, m), max(hi, M))
    moving = max(spans, key=lambda a: spans[a][1] - spans[a][0])
    hold = sum(1 for r in rows if r["pdf_best_where_tuned"] == 2 * r["tables"]
               and r["fuzzy_better_elsewhere"] == 4 * r["tables"])
    where = ", ".join(f"{r['axis']} = {_value(r['axis'], r['value'])}" for r in inside[:6])
    if len(inside) > 6:
        where += f" and {len(inside) - 6} more"
    text = [
        f"Over the {n} swept values PDF's untuned-class average runs from "
        f"{min(untuned):.1f} to {max(untuned):.1f} counts (the paper: "
        f"{paper['dec'][0]:.1f} at friction decrease, {paper['rnd'][0]:.1f} at random).",
        (f"It lands in the paper's range in both untuned classes at {len(inside)} of {n} "
         f"values ({where})." if inside else
         f"At none of the {n} values does it land in the paper's range −17…−9 in both "
         "untuned classes."),
        f"It moves most along {_AXIS_NAMES.get(moving, moving)}: from "
        f"{spans[moving][0]:.1f} to {spans[moving][1]:.1f} counts.",
        f"Closest to the paper overall: {best['axis']} = {_value(best['axis'], best['value'])} "
        f"(rms distance {best['rms_distance']:.2f} counts over the 12 cells; PDF "
        f"{best['pdf_dec_mean']:.1f} / {best['pdf_rnd_mean']:.1f} at decrease / random).",
        f"The paper's verdicts (PDF best where tuned, fuzzy2 better elsewhere) all hold at "
        f"{hold} of {n} values.",
    ]
    return " ".join(text)


def write_report(outdir: str, *, targets_per_class: int = 10, repeats: int = 10,
                 seed: int = 1, progress: bool = False,
                 sweep: Optional[Dict[str, Any]] = None) -> List[str]:
    """Writes the figures of :data:`FILES` and ``report.md`` into ``outdir`` (created if
    needed); returns the paths written. ``sweep``: the keyword arguments of
    :func:`pytwinworm.sweep_paper` for the sweep section (default :data:`SWEEP`)."""
    plt = _optional.pyplot()
    os.makedirs(outdir, exist_ok=True)
    written: List[str] = []

    def save(fig: object, name: str) -> None:
        path = os.path.join(outdir, name)
        fig.savefig(path, dpi=110)  # type: ignore[attr-defined]
        plt.close(fig)
        written.append(path)

    plant = Plant()
    save(plot.fuzzy_surface(paper_two_input()), "surface.png")
    save(plot.memberships(paper_two_input()), "memberships.png")
    target = plant.class_targets("friction-increase", 1, seed)[0]
    traces = [simulate(plant, c, target, 1.5, seed) for c in (PD(), Fuzzy1(), Fuzzy2(), PDF())]
    save(plot.response(traces), "response.png")
    compliant = simulate(Plant(compliant=True), Fuzzy2(), target, 1.5, seed)
    save(plot.compliant_response(compliant), "compliant.png")
    fig, (whole, zoom) = plt.subplots(2, 1, figsize=(7.0, 7.0))
    plot.friction_profile(plant, span=(0.0, 2 * math.pi), targets=targets_per_class, ax=whole)
    pitch = 2 * math.pi / plant.teeth
    plot.friction_profile(plant, span=(target - 1.5 * pitch, target + 1.5 * pitch),
                          targets=targets_per_class, ax=zoom)
    zoom.set_title("three tooth pitches around the move's target")
    save(fig, "friction.png")
    table = run_table(plant, targets_per_class=targets_per_class, repeats=repeats, seed=seed,
                      progress=progress)
    save(plot.table_bars(table), "table1.png")
    sweep_args: Dict[str, Any] = {**SWEEP, **(sweep or {})}
    swept = sweep_paper(seed=seed, frame=False, **sweep_args)
    save(plot.sweep_figure(swept), "sweep.png")

    moves: Dict[str, str] = {t.controller.kind: f"{t.final_error}" for t in traces}
    lines = [
        "# twinworm report",
        "",
        f"Simulated with pytwinworm: default twinworm-plant parameters, seed {seed}.",
        "",
        "## Table 1",
        "",
        table.to_markdown(),
        "```text",
        table.render().rstrip(),
        "```",
        "",
        "## What explains the paper's numbers: the sweep",
        "",
        f"A reduced Table 1 ({sweep_args['targets_per_class']} targets x "
        f"{sweep_args['repeats']} moves per class, seeds {seed}..{seed + sweep_args['seeds'] - 1}"
        f"; the paper: 10 x 10) of fuzzy2 and PDF, one parameter varied at a time: PDF's "
        "pole fixed at 20–120 rad/s on the rigid wheel and the compliant drive; on the "
        f"compliant drive, with PDF's pole tuned, {sweep_args['steps']} values each of the "
        f"mesh stiffness, the dead band and T_d/T_s over ±{100 * sweep_args.get('span', 0.3):.0f} "
        "% of the default (clipped to "
        "the sane range). The controllers are designed from each point's true parameters. "
        "The report runs fewer seeds and values than `twinworm sweep` (3 seeds, 5 values) "
        "to keep its run time short; cells are average / avg deviation, counts, mean over "
        "the seeds; `in paper range`: untuned classes where PDF's average is in −17…−9.",
        "",
        sweep_findings(swept),
        "",
        sweep_markdown(swept),
        "## One move",
        "",
        f"Target {math.degrees(target):.4f}° (a friction-increase position); final errors in "
        "counts: " + ", ".join(f"{k} {v}" for k, v in moves.items()) + ".",
        "",
        f"The same fuzzy2 move on the compliant drive: final error {compliant.final_error} "
        f"counts, limit cycle {compliant.limit_cycle}; peak shaft torque "
        f"{abs(compliant.shaft_torque).max():.1f} N·m, peak mesh torque "
        f"{abs(compliant.mesh_torque).max():.1f} N·m.",
        "",
        "## Figures",
        "",
    ]
    for name, what in FILES.items():
        lines += [f"### {name}", "", what + ".", "", f"![{name}]({name})", ""]
    path = os.path.join(outdir, "report.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    written.append(path)
    return written
