"""Imported fuzzy systems from Python: pytwinworm against pyfuzzylite, engine by engine.

The engines are pyfuzzylite's own examples (the ``.fll`` files inside the installed package,
read from there and never copied). Each one twinworm accepts is loaded by both libraries from
the same file and evaluated on the same points, uniform over 2 %..98 % of every input range:
pytwinworm with ``tw.fuzzy.load(path).evaluate_many`` (exact integrals where the shapes allow,
quadrature elsewhere), pyfuzzylite with one vectorised ``Engine.process`` at the resolution the
file gives (its integral defuzzifiers sample the output set at that many cells).

Printed per engine: both times per point, their ratio (pyfuzzylite / pytwinworm, so above 1
means pytwinworm is faster), and the largest difference of the outputs as a share of the
output range, which for pyfuzzylite's sampled centroid is of the order of one cell. Then the
geometric mean of the ratios. A benchmark, not a test: nothing is asserted; the agreement
itself is tested in ``tests/test_fuzzy_files.py`` at a fine resolution. Run by
``scripts/bench-python``; best of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import platform
import sys
import time
from typing import Callable, List, Optional, Tuple

import numpy as np

import pytwinworm as tw


def best(f: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def fuzzylite_outputs(engine, xs: np.ndarray) -> np.ndarray:
    """pyfuzzylite's outputs at the rows of ``xs``, one vectorised ``process``."""
    for variable, column in zip(engine.input_variables, xs.T):
        variable.value = column
    engine.process()
    return np.stack([np.broadcast_to(np.asarray(o.value, dtype=float), len(xs))
                     for o in engine.output_variables], axis=1)


def largest_difference(ours: np.ndarray, theirs: np.ndarray, width: np.ndarray) -> float:
    """The largest |ours - theirs| over the output ranges' widths; a point where exactly one
    side found no rule fired counts as infinite."""
    both_nan = np.isnan(ours) & np.isnan(theirs)
    diff = np.where(both_nan, 0.0, np.abs(ours - theirs))
    return float(np.max(np.where(np.isnan(diff), np.inf, diff / width), initial=0.0))


Row = Tuple[str, str, float, float, float]


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=2_000, help="points per engine")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    try:
        import fuzzylite as fl
    except ImportError:
        print("pyfuzzylite not installed: the imported engines are skipped", file=sys.stderr)
        return 0

    files = sorted((pathlib.Path(fl.__file__).parent / "examples").rglob("*.fll"))
    rng = np.random.default_rng(0)
    rows: List[Row] = []
    rejected = 0
    for path in files:
        try:
            ours_system = tw.fuzzy.load(path)
        except ValueError:
            rejected += 1
            continue
        engine = fl.FllImporter().from_file(str(path))
        lo = np.array([r[0] for r in ours_system.input_ranges])
        hi = np.array([r[1] for r in ours_system.input_ranges])
        xs = lo + (hi - lo) * rng.uniform(0.02, 0.98, size=(args.points, len(lo)))
        columns = list(xs.T)
        width = np.array([r[1] - r[0] for r in ours_system.output_ranges])
        # A Takagi-Sugeno output may declare an empty range: compare absolutely there.
        width = np.where(width > 0, width, 1.0)

        def ours_run(system=ours_system, columns=columns) -> np.ndarray:
            return np.asarray(system.evaluate_many(*columns), dtype=float).reshape(len(xs), -1)

        def theirs_run(engine=engine, xs=xs) -> np.ndarray:
            return fuzzylite_outputs(engine, xs)

        ours_t = best(ours_run, args.repeat) / args.points
        theirs_t = best(theirs_run, args.repeat) / args.points
        kind = type(engine.output_variables[0].defuzzifier).__name__ \
            if engine.output_variables else "-"
        rows.append((f"{path.parent.name}/{path.stem}", kind, ours_t, theirs_t,
                     largest_difference(ours_run(), theirs_run(), width)))

    print(f"pyfuzzylite {fl.__version__} examples: {len(files)} read, {len(rows)} accepted by "
          f"pytwinworm {tw.__version__} ({rejected} refused); {args.points:,} points each; "
          f"Python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}; "
          f"best of {args.repeat}")
    print(f"{'engine':<40} {'defuzzifier':<16} {'pytwinworm':>11} {'pyfuzzylite':>12} "
          f"{'ratio':>8} {'max |diff|/range':>17}")
    for name, kind, ours_t, theirs_t, diff in rows:
        print(f"{name:<40} {kind:<16} {fmt(ours_t):>11} {fmt(theirs_t):>12} "
              f"{theirs_t / ours_t:>7.1f}x {diff:>17.1e}")
    if rows:
        ratios = [theirs_t / ours_t for _, _, ours_t, theirs_t, _ in rows]
        geo = math.exp(sum(math.log(r) for r in ratios) / len(ratios))
        slower = [name for (name, *_), r in zip(rows, ratios) if r < 1.0]
        print(f"geometric mean: pytwinworm {geo:,.1f}x faster per point; slower than "
              f"pyfuzzylite on {len(slower)} of {len(rows)}"
              + (f" ({', '.join(slower)})" if slower else ""))
    return 0


def fmt(seconds: float) -> str:
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.2f} ms"
    if seconds >= 1e-6:
        return f"{seconds * 1e6:.2f} us"
    return f"{seconds * 1e9:.0f} ns"


if __name__ == "__main__":
    sys.exit(main())
