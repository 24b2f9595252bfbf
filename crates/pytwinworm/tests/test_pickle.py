"""Every Python object pickles (multiprocessing, Ray and Dask ship them to workers)."""

from __future__ import annotations

import copy
import multiprocessing
import pickle

import numpy as np
import pytest

import pytwinworm as tw
from conftest import README_INPUTS, README_OUTPUT, README_RULES


def roundtrip(obj):
    for protocol in range(2, pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(obj, protocol=protocol))
        yield back
    yield copy.deepcopy(obj)


def test_mamdani_systems(paper2, paper1):
    custom = tw.fuzzy.Mamdani(README_INPUTS, README_OUTPUT, README_RULES, no_rule=0.0,
                              defuzzifier="centroid:101", and_="product")
    x = np.linspace(-0.1, 1.1, 301)
    for m, cols in ((paper2, (x, x - 0.5)), (paper1, (x,)), (custom, (x, x - 0.5)),
                    (paper2.with_options(no_rule=0.5, defuzzifier="weighted_average"), (x, -x))):
        for back in roundtrip(m):
            assert back == m and back.paper == m.paper
            assert back.no_rule == m.no_rule and back.defuzzifier == m.defuzzifier
            assert np.array_equal(back.evaluate_many(*cols), m.evaluate_many(*cols),
                                  equal_nan=True)


def test_plant_and_controllers():
    objs = [tw.Plant(), tw.Plant(model="lugre", inertia=2.0, dac_bits=None,
                                 static_friction_a=(12.0, ((1, 1.0, 0.2), (90, 0.5, 0.1)))),
            tw.PD(zeta=1.5), tw.Fuzzy1(still_ticks=20), tw.Fuzzy2(gain_step=0.1),
            tw.Fuzzy2(rules=tw.fuzzy.Mamdani(*(tw.fuzzy.paper_two_input().inputs,
                                               tw.fuzzy.paper_two_input().output,
                                               tw.fuzzy.paper_two_input().rules[:4]))),
            tw.PDF(pole=80.0)]
    for obj in objs:
        for back in roundtrip(obj):
            assert back == obj and type(back) is type(obj)
            assert back.params().keys() == obj.params().keys()


def test_trace_and_table():
    t = tw.simulate(tw.Plant(), tw.Fuzzy2(), 1.0, 0.3, 2)
    table = tw.run_table(targets_per_class=1, repeats=1)
    for back in roundtrip(t):
        assert back.summary == t.summary and back.controller == t.controller
        assert np.array_equal(back.kp, t.kp) and np.array_equal(back.counts, t.counts)
    for back in roundtrip(table):
        assert back == table and str(back) == str(table)


def test_model_pickles():
    m = tw.Model.of_plant(tw.Plant())
    for back in roundtrip(m):
        assert back == m and back.to_toml() == m.to_toml()


def _final_error(args):
    plant, controller, target, seed = args
    return tw.simulate(plant, controller, target, 1.5, seed).final_error


def test_a_sweep_spreads_over_processes():
    """Objects go to spawned worker processes by pickle and give the same results."""
    jobs = [(tw.Plant(), c, 1.0 + 0.1 * k, k) for k, c in
            enumerate([tw.PD(), tw.Fuzzy1(), tw.Fuzzy2(), tw.PDF()])]
    here = [_final_error(j) for j in jobs]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        there = pool.map(_final_error, jobs)
    assert there == here
