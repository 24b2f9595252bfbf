"""Fuzzy inference from Python: pytwinworm against scikit-fuzzy and pyfuzzylite.

The same system everywhere: the paper's two-input rule base (error 3 terms on [0, 1],
velocity 5 terms on [-1, 1], dkp 3 terms on [0, 1], 8 rules, min/min/max, centroid), built
in each library from ``pytwinworm.fuzzy.paper_two_input()``'s own description. Inputs are
uniform over the input space (a share fires no rule) and cycled through, never one point.

Measured, per library: one ``evaluate`` called from Python (the call, argument conversion
and inference; the loop over the inputs included), and the evaluation of an array of points
(pytwinworm: ``evaluate_many`` on 10^6 points; the peers on fewer points, since
scikit-fuzzy's vectorised path holds a (points x 1001) array and the per-point cost is what
is compared). Also the largest deviation from pytwinworm's exact centroid. Run by
``scripts/bench-python``; best of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

import pytwinworm as tw

Row = Tuple[str, str, float, int, float, float]


def best(f: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def single(evaluate: Callable[[float, float], object], pairs: Sequence[Tuple[float, float]],
           repeat: int) -> float:
    def run() -> None:
        for e, v in pairs:
            evaluate(e, v)
    return best(run, repeat) / len(pairs)


def skfuzzy_system(paper: tw.fuzzy.Mamdani):
    import skfuzzy
    from skfuzzy import control as ctrl

    (en, (elo, ehi), et), (vn, (vlo, vhi), vt) = paper.inputs
    on, (olo, ohi), ot = paper.output
    error = ctrl.Antecedent(np.linspace(elo, ehi, 1001), en)
    velocity = ctrl.Antecedent(np.linspace(vlo, vhi, 2001), vn)
    dkp = ctrl.Consequent(np.linspace(olo, ohi, 1001), on, defuzzify_method="centroid")
    for var, terms in ((error, et), (velocity, vt), (dkp, ot)):
        for name, (a, b, c) in terms.items():
            var[name] = skfuzzy.trimf(var.universe, [a, b, c])
    rules = [ctrl.Rule(error[e] & velocity[v], dkp[o]) for (e, v), o in paper.rules]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


def fuzzylite_engine(paper: tw.fuzzy.Mamdani, resolution: int):
    import fuzzylite as fl

    def inputs():
        for name, (lo, hi), terms in paper.inputs:
            yield fl.InputVariable(name=name, minimum=lo, maximum=hi, lock_range=True,
                                   terms=[fl.Triangle(t, *p) for t, p in terms.items()])

    on, (olo, ohi), ot = paper.output
    output = fl.OutputVariable(name=on, minimum=olo, maximum=ohi, lock_range=False,
                               default_value=math.nan, aggregation=fl.Maximum(),
                               defuzzifier=fl.Centroid(resolution=resolution),
                               terms=[fl.Triangle(t, *p) for t, p in ot.items()])
    names = paper.input_names
    rules = [fl.Rule.create(f"if {names[0]} is {e} and {names[1]} is {v} then {on} is {o}")
             for (e, v), o in paper.rules]
    block = fl.RuleBlock(conjunction=fl.Minimum(), disjunction=fl.Maximum(),
                         implication=fl.Minimum(), activation=fl.General(), rules=rules)
    return fl.Engine(input_variables=list(inputs()), output_variables=[output],
                     rule_blocks=[block])


def fuzzylite_evaluate(engine):
    e_var, v_var = engine.input_variables
    out = engine.output_variables[0]

    def evaluate(e, v):
        e_var.value = e
        v_var.value = v
        engine.process()
        return out.value
    return evaluate


def deviation(got: np.ndarray, exact: np.ndarray) -> float:
    fired = ~np.isnan(exact)
    ok = fired & ~np.isnan(got)
    return float(np.max(np.abs(got[ok] - exact[ok]))) if ok.any() else math.nan


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000, help="evaluate_many size")
    ap.add_argument("--peer-points", type=int, default=2_000, help="array size for peers")
    ap.add_argument("--single", type=int, default=20_000, help="single calls per timing")
    ap.add_argument("--peer-single", type=int, default=300, help="single calls, peers")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)

    rng = np.random.default_rng(0)
    e = rng.uniform(0.0, 1.0, args.points)
    v = rng.uniform(-1.0, 1.0, args.points)
    pairs = list(zip(e[: args.single].tolist(), v[: args.single].tolist()))
    peer_pairs = pairs[: args.peer_single]
    pe, pv = e[: args.peer_points], v[: args.peer_points]

    exact = tw.fuzzy.paper_two_input()
    sampled = exact.with_options(defuzzifier="centroid:1001")
    ref = exact.evaluate_many(e, v)
    rows: List[Row] = []

    for label, m, n in (("pytwinworm (exact centroid)", exact, args.points),
                        ("pytwinworm (centroid:1001)", sampled, min(args.points, 50_000))):
        one = single(m.evaluate, pairs[: n], args.repeat)
        many = best(lambda m=m, n=n: m.evaluate_many(e[:n], v[:n]), args.repeat) / n
        rows.append((label, "Rust", one, n, many, deviation(m.evaluate_many(e[:n], v[:n]),
                                                              ref[:n])))

    try:
        import fuzzylite as fl

        engine = fuzzylite_engine(exact, 1000)
        evaluate = fuzzylite_evaluate(engine)
        one = single(evaluate, peer_pairs, args.repeat)
        e_var, v_var = engine.input_variables

        def vector() -> np.ndarray:
            e_var.value = pe
            v_var.value = pv
            engine.process()
            return np.asarray(engine.output_variables[0].value, dtype=float)

        many = best(vector, args.repeat) / args.peer_points
        rows.append((f"pyfuzzylite {fl.__version__} (Centroid, 1000)", "Python+numpy", one,
                     args.peer_points, many, deviation(vector(), ref[: args.peer_points])))
    except ImportError:
        print("pyfuzzylite not installed: skipped", file=sys.stderr)

    try:
        import skfuzzy

        sim = skfuzzy_system(exact)

        def sk_one(a: float, b: float) -> float:
            sim.input["error"] = a
            sim.input["velocity"] = b
            try:
                sim.compute()
                return float(sim.output["dkp"])
            except (ValueError, KeyError, AssertionError):
                return math.nan  # no rule fired: scikit-fuzzy raises

        one = single(sk_one, peer_pairs, args.repeat)
        n = min(args.peer_points, 500)

        def sk_many() -> np.ndarray:
            return np.array([sk_one(a, b) for a, b in zip(pe[:n].tolist(), pv[:n].tolist())])

        many = best(sk_many, max(1, args.repeat // 2)) / n
        rows.append((f"scikit-fuzzy {skfuzzy.__version__} (1001-point universe)",
                     "Python+numpy", one, n, many, deviation(sk_many(), ref[:n])))
    except ImportError:
        print("scikit-fuzzy not installed: skipped", file=sys.stderr)

    print(f"paper two-input system, 8 rules; Python {platform.python_version()}, "
          f"numpy {np.__version__}, pytwinworm {tw.__version__}, {platform.machine()}; "
          f"best of {args.repeat}")
    print(f"{'implementation':<44} {'engine':<13} {'one evaluate':>13} "
          f"{'array of N':>11} {'per point':>11} {'max |y - exact|':>16}")
    for label, engine_kind, one, n, many, dev in rows:
        print(f"{label:<44} {engine_kind:<13} {fmt(one):>13} {n:>11,} {fmt(many):>11} "
              f"{dev:>16.1e}")
    base_one, base_many = rows[0][2], rows[0][4]
    for label, _, one, _, many, _ in rows[2:]:
        print(f"  pytwinworm exact is {one / base_one:,.0f}x faster per call and "
              f"{many / base_many:,.0f}x per array point than {label.split(' (')[0]}")
    goals = [("one evaluate <= 1 us", base_one <= 1e-6),
             ("evaluate_many <= 100 ns per point", base_many <= 100e-9)]
    print("budgets (docs/design.md): " + "; ".join(f"{g}: {'met' if ok else 'NOT met'}"
                                             for g, ok in goals))
    return 0


def fmt(seconds: float) -> str:
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.2f} ms"
    if seconds >= 1e-6:
        return f"{seconds * 1e6:.2f} us"
    return f"{seconds * 1e9:.0f} ns"


if __name__ == "__main__":
    sys.exit(main())
