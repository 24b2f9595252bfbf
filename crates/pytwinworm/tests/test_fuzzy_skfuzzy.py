"""The sampled centroid against scikit-fuzzy, an independent implementation.

scikit-fuzzy evaluates the same system on sampled universes: memberships interpolated on a
grid, clip with fmin, aggregate with fmax, and ``defuzz(..., "centroid")``, which integrates
the sampled polyline piece by piece. Its error against the exact centroid is the sampling
error of the polyline (kinks between grid points), of order h² per kink; our
``centroid:1001`` is the MATLAB-style Riemann sum ``Σ y μ / Σ μ`` over the same 1001 points,
with an error of order h. Both are compared with the exact centroid and with each other
within those bounds, and the Riemann sum is recomputed from scikit-fuzzy's own aggregated
set to rounding.
"""

from __future__ import annotations

import numpy as np
import pytest

import pytwinworm as tw

skfuzzy = pytest.importorskip("skfuzzy")
from skfuzzy import control as ctrl  # noqa: E402

N = 1001
H = 1.0 / (N - 1)


def skfuzzy_paper_system(paper2: tw.fuzzy.Mamdani) -> ctrl.ControlSystemSimulation:
    """The paper's two-input system built in scikit-fuzzy from our own description."""
    (ename, (elo, ehi), eterms), (vname, (vlo, vhi), vterms) = paper2.inputs
    oname, (olo, ohi), oterms = paper2.output
    # Grids with every vertex on a grid point: interpolation is then exact for triangles.
    error = ctrl.Antecedent(np.linspace(elo, ehi, 1001), ename)
    velocity = ctrl.Antecedent(np.linspace(vlo, vhi, 2001), vname)
    dkp = ctrl.Consequent(np.linspace(olo, ohi, N), oname, defuzzify_method="centroid")
    for var, terms in ((error, eterms), (velocity, vterms), (dkp, oterms)):
        for name, (a, b, c) in terms.items():
            var[name] = skfuzzy.trimf(var.universe, [a, b, c])
    rules = [ctrl.Rule(error[e] & velocity[v], dkp[out]) for (e, v), out in paper2.rules]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


def test_sampled_centroid_agrees_with_scikit_fuzzy(paper2):
    sim = skfuzzy_paper_system(paper2)
    sampled = paper2.with_options(defuzzifier=f"centroid:{N}")
    rng = np.random.default_rng(2024)
    points = [(0.0, -0.8), (0.3, 0.6), (0.4, -0.8), (0.5, 0.0), (1.0, 1.0)]
    points += [(float(e), float(v)) for e, v in zip(rng.uniform(0, 1, 150),
                                                    rng.uniform(-1, 1, 150))]
    worst = {"sk-exact": 0.0, "ours-exact": 0.0, "ours-sk": 0.0}
    compared = 0
    for e, v in points:
        exact = paper2.evaluate(e, v)
        if exact is None:
            continue  # scikit-fuzzy raises when no rule fires
        sim.input["error"] = e
        sim.input["velocity"] = v
        sim.compute()
        sk = float(sim.output["dkp"])
        ours = sampled.evaluate(e, v)
        worst["sk-exact"] = max(worst["sk-exact"], abs(sk - exact))
        worst["ours-exact"] = max(worst["ours-exact"], abs(ours - exact))
        worst["ours-sk"] = max(worst["ours-sk"], abs(ours - sk))
        compared += 1
    assert compared > 100
    print(f"max deviations over {compared} points: {worst}")
    # The polyline centroid errs by O(h²) at each kink; the Riemann sum by O(h).
    assert worst["sk-exact"] < 10 * H * H
    assert worst["ours-exact"] < H
    assert worst["ours-sk"] < H
    # And the sampling is real: neither is the exact value to rounding.
    assert worst["ours-exact"] > 1e-9


def test_riemann_sum_over_scikit_fuzzy_aggregate(paper2):
    """Our centroid:1001 is exactly the Riemann sum over the aggregated set, which here is
    built by scikit-fuzzy's primitives from the clip levels of our trace."""
    sampled = paper2.with_options(defuzzifier=f"centroid:{N}")
    y = np.linspace(0.0, 1.0, N)
    mfs = {name: skfuzzy.trimf(y, list(p)) for name, p in paper2.output[2].items()}
    rng = np.random.default_rng(5)
    for e, v in zip(rng.uniform(0, 1, 200), rng.uniform(-1, 1, 200)):
        t = paper2.trace(e, v)
        if not t["fired"]:
            continue
        agg = np.zeros_like(y)
        for name, h in t["levels"].items():
            agg = np.fmax(agg, np.fmin(h, mfs[name]))
        want = float(np.sum(y * agg) / np.sum(agg))
        assert abs(sampled.evaluate(e, v) - want) < 1e-12
        # scikit-fuzzy's own centroid of that aggregate is within its sampling error.
        assert abs(skfuzzy.defuzz(y, agg, "centroid") - t["output"]) < 10 * H * H
