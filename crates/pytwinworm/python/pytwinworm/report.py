"""``python -m pytwinworm report OUTDIR``: the figures as PNG and a markdown page."""

from __future__ import annotations

import math
import os
from typing import Dict, List

from . import _optional, plot
from ._pytwinworm import PD, PDF, Fuzzy1, Fuzzy2, Plant
from .experiment import run_table
from .fuzzy import paper_two_input
from .sim import simulate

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
}


def write_report(outdir: str, *, targets_per_class: int = 10, repeats: int = 10,
                 seed: int = 1, progress: bool = False) -> List[str]:
    """Writes the figures of :data:`FILES` and ``report.md`` into ``outdir`` (created if
    needed); returns the paths written."""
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
