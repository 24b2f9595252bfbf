"""The fuzzy engine from Python: the Rust results bit for bit, options, traces, shapes."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import pytwinworm as tw
from pytwinworm import _testing

#: The paper's two-input system at hand-computed points (the Rust unit test's table).
HAND = [
    ((0.0, -0.8), 169 / 410),
    ((0.3, 0.6), 631 / 1290),
    ((0.4, -0.8), 271 / 570),
    ((0.5, 0.0), 1 / 2),
    ((1.0, 1.0), 1 / 6),
    ((0.0, 0.0), None),
]


def grid(n: int = 81) -> tuple[np.ndarray, np.ndarray]:
    """Inputs over and beyond both universes, the vertices included, NaN and ±inf."""
    e = np.concatenate([np.linspace(-0.2, 1.2, n), [0.0, 0.25, 0.5, 0.75, 1.0, np.nan,
                                                    np.inf, -np.inf, 1e-300, 1 - 1e-16]])
    v = np.concatenate([np.linspace(-1.2, 1.2, n), [-1.0, -0.5, 0.0, 0.5, 1.0, np.nan,
                                                    np.inf, -np.inf, -1e-300, 1e-16]])
    E, V = np.meshgrid(e, v, indexing="ij")
    return E.ravel(), V.ravel()


def bits(x: float | None) -> object:
    return None if x is None else np.float64(x).view(np.uint64)


@pytest.mark.parametrize("inputs, want", HAND)
def test_paper_two_input_hand_values(paper2, inputs, want):
    got = paper2.evaluate(*inputs)
    if want is None:
        assert got is None
    else:
        # The Rust unit test's tolerance: the centroid is exact up to rounding.
        assert abs(got - want) <= 1e-15


def test_paper_two_input_is_the_rust_code_bit_for_bit(paper2):
    e, v = grid()
    many = paper2.evaluate_many(e, v)
    for k in range(len(e)):
        ref = _testing.reference_paper_two_input(e[k], v[k])
        assert bits(paper2.evaluate(e[k], v[k])) == bits(ref), (e[k], v[k])
        assert (ref is None and np.isnan(many[k])) or bits(float(many[k])) == bits(ref)


def test_paper_one_input_hand_values_and_rust_bits(paper1):
    assert abs(paper1.evaluate(0.0) - 5 / 6) <= 1e-15
    assert abs(paper1.evaluate(0.5) - 1 / 2) <= 1e-15
    assert abs(paper1.evaluate(1.0) - 1 / 6) <= 1e-15
    assert abs(paper1.evaluate(0.25) - 47 / 84) <= 1e-15
    assert paper1.evaluate(float("nan")) is None
    assert paper1.evaluate(-3.0) == paper1.evaluate(0.0)
    x = np.concatenate([np.linspace(-0.5, 1.5, 2001), [np.nan, np.inf, -np.inf]])
    many = paper1.evaluate_many(x)
    for k, xk in enumerate(x):
        ref = _testing.reference_paper_one_input(xk)
        assert bits(paper1.evaluate(xk)) == bits(ref)
        assert (ref is None and np.isnan(many[k])) or bits(float(many[k])) == bits(ref)


@pytest.mark.parametrize("paper", ["paper2", "paper1"])
def test_a_system_built_from_the_paper_definitions_gives_the_same_bits(paper, request):
    """The run-time sized engine (any Mamdani built in Python) against the paper's
    const-generic Rust system: same memberships, same rules, same bits."""
    p = request.getfixturevalue(paper)
    built = tw.fuzzy.Mamdani(p.inputs, p.output, p.rules)
    assert built.paper is None and p.paper is not None
    if len(p.input_names) == 2:
        cols = grid()
    else:
        cols = (np.concatenate([np.linspace(-0.5, 1.5, 4001), [np.nan]]),)
    a = p.evaluate_many(*cols)
    b = built.evaluate_many(*cols)
    assert np.array_equal(a.view(np.uint64), b.view(np.uint64))
    for opts in ({"defuzzifier": "centroid:1001"}, {"defuzzifier": "weighted_average"},
                 {"and_": "product"}, {"no_rule": 0.0}):
        a = p.with_options(**opts).evaluate_many(*cols)
        b = built.with_options(**opts).evaluate_many(*cols)
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), opts
        assert p.with_options(**opts).paper == p.paper


def test_evaluate_many_equals_evaluate_elementwise(design):
    rng = np.random.default_rng(7)
    e = rng.uniform(-0.1, 1.1, 2000)
    v = rng.uniform(-1.1, 1.1, 2000)
    out = design.evaluate_many(e, v)
    for k in range(len(e)):
        one = design.evaluate(e[k], v[k])
        assert (one is None and np.isnan(out[k])) or bits(float(out[k])) == bits(one)


def test_evaluate_many_keeps_shapes_and_accepts_array_likes(paper2):
    e = np.linspace(0, 1, 12).reshape(3, 4)
    v = np.linspace(-1, 1, 12).reshape(3, 4)
    out = paper2.evaluate_many(e, v)
    assert out.shape == (3, 4)
    assert np.array_equal(out.ravel(), paper2.evaluate_many(e.ravel(), v.ravel()),
                          equal_nan=True)
    # Fortran order, strided views, lists, ints, float32: converted, same values.
    assert np.array_equal(paper2.evaluate_many(np.asfortranarray(e), np.asfortranarray(v)),
                          out, equal_nan=True)
    big_e = np.linspace(0, 1, 24)
    big_v = np.linspace(-1, 1, 24)
    assert np.array_equal(paper2.evaluate_many(big_e[::2], big_v[::2]),
                          paper2.evaluate_many(big_e[::2].copy(), big_v[::2].copy()),
                          equal_nan=True)
    assert paper2.evaluate_many([0.5, 1.0], [0.0, 1.0]).tolist() == \
        [paper2.evaluate(0.5, 0.0), paper2.evaluate(1.0, 1.0)]
    assert paper2.evaluate_many(np.array([1]), np.array([1]))[0] == paper2.evaluate(1.0, 1.0)
    f32 = paper2.evaluate_many(np.float32([0.3]), np.float32([0.6]))
    assert f32.dtype == np.float64
    assert paper2.evaluate_many(np.array([]), np.array([])).shape == (0,)
    assert paper2.evaluate_many(0.5, 0.0).shape == ()


def test_numpy_scalars_and_ints_are_numbers(paper2):
    assert paper2.evaluate(np.float64(0.3), np.float32(0.5)) == paper2.evaluate(0.3, float(np.float32(0.5)))
    assert paper2.evaluate(1, 1) == paper2.evaluate(1.0, 1.0)
    assert paper2.evaluate(np.array(0.3), 0.6) == paper2.evaluate(0.3, 0.6)


def test_an_array_is_not_a_number_even_of_one_element(paper2):
    # numpy deprecates reading a 1-element array as a scalar; the bindings refuse it, naming
    # the argument, where a number is expected (evaluate_many takes arrays).
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for bad in (np.array([0.3]), np.array([[0.3]])):
            with pytest.raises(ValueError, match=r"^evaluate: input 0 \(error\): expected a number, got an array of shape \[1"):
                paper2.evaluate(bad, 0.6)
            with pytest.raises(ValueError, match="no_rule"):
                tw.fuzzy.paper_two_input(no_rule=bad)


def test_no_rule_fallback(paper2):
    z = paper2.with_options(no_rule=0.0)
    assert z.evaluate(0.0, 0.0) == 0.0
    assert z.evaluate(float("nan"), 0.3) == 0.0
    assert not np.isnan(z.evaluate_many(np.array([0.0]), np.array([0.0]))).any()
    assert z.no_rule == 0.0 and paper2.no_rule is None
    assert z.with_options(no_rule=None).evaluate(0.0, 0.0) is None


def test_weighted_average_is_the_mean_of_term_centroids(design):
    wa = design.with_options(defuzzifier="weighted_average")
    t = wa.trace(0.75, 0.75)
    # Term centroids: small (0, 0, .5) -> 1/6, medium (0, .5, 1) -> 1/2.
    h = t["levels"]
    want = (h["small"] / 6 + h["medium"] / 2) / (h["small"] + h["medium"])
    assert abs(t["output"] - want) < 1e-15


def test_sampled_centroid_is_the_riemann_sum(design):
    n = 1001
    s = design.with_options(defuzzifier="centroid:1001")
    for e, v in [(0.75, 0.0), (0.6, 0.8), (0.9, 0.1)]:
        t = design.trace(e, v)
        y = np.linspace(0.0, 1.0, n)
        mu = design.output_membership(t["levels"], y)
        want = float(np.sum(y * mu) / np.sum(mu))
        assert abs(s.evaluate(e, v) - want) < 1e-12


def test_product_and_multiplies_the_degrees(paper2):
    p = paper2.with_options(and_="product")
    t = p.trace(0.3, 0.6)
    de, dv = t["degrees"]
    # (medium, PM) -> medium is rule 4 in row-major table order.
    assert p.rules[4] == (("medium", "PM"), "medium")
    assert t["strengths"][4] == de["medium"] * dv["PM"]
    assert p.and_ == "product"


def test_trace_is_consistent_with_evaluate(paper2, design):
    for m in (paper2, design):
        for x in [(0.3, 0.6), (0.0, 0.0), (0.9, -0.2), (float("nan"), 0.1)]:
            t = m.trace(*x)
            assert bits(t["output"]) == bits(m.evaluate(*x))
            assert t["fired"] == (t["output"] is not None)
            assert len(t["strengths"]) == len(m.rules)
            for (ante, out, *_), s in zip(m.rules, t["strengths"]):
                degrees = [t["degrees"][k][term] for k, term in enumerate(ante)]
                assert s == min(degrees)
                assert t["levels"][out] >= s
    t = paper2.trace(0.3, 0.6)
    assert t["degrees"][0]["small"] == pytest.approx(0.4, abs=1e-15)
    assert t["degrees"][1]["PM"] == pytest.approx(0.8, abs=1e-15)
    assert t["inputs"] == {"error": 0.3, "velocity": 0.6}


def test_rule_weights_scale_strengths():
    m = tw.fuzzy.Mamdani(
        inputs=[("x", (0.0, 1.0), {"lo": (0, 0, 1), "hi": (0, 1, 1)})],
        output=("y", (0.0, 1.0), {"lo": (0, 0, 1), "hi": (0, 1, 1)}),
        rules=[(("lo",), "hi", 0.5), ("hi", "lo")],  # a bare term name for one input
    )
    t = m.trace(0.0)
    assert t["strengths"] == [0.5, 0.0]
    assert m.rules[0] == (("lo",), "hi", 0.5)
    # Only "hi" (0, 1, 1) clipped at 0.5: the centroid of min(0.5, y) on [0, 1].
    area = 0.5 ** 2 / 2 + 0.5 * 0.5
    moment = 0.5 ** 3 / 3 + 0.5 * (1 - 0.25) / 2
    assert abs(m.evaluate(0.0) - moment / area) < 1e-15


def test_shoulders_trapezoids_and_many_inputs():
    m = tw.fuzzy.Mamdani(
        inputs=[("a", (0.0, 1.0), {"low": (0, 0, 0.5), "high": (0.5, 1, 1)}),
                ("b", (0.0, 10.0), {"mid": (2, 4, 6, 8)}),
                ("c", (-1.0, 1.0), {"any": (-1, -1, 1, 1)})],
        output=("y", (0.0, 1.0), {"small": (0, 0, 0.2, 0.6), "big": (0.4, 0.8, 1, 1)}),
        rules=[(("low", "mid", None), "small"), (("high", None, "any"), "big")],
    )
    assert m.membership("a", "low", [0.0])[0] == 1.0   # shoulder: 1 at its edge peak
    assert m.membership("a", "high", [1.0])[0] == 1.0
    assert m.membership("b", "mid", [5.0, 3.0, 9.0]).tolist() == [1.0, 0.5, 0.0]
    assert m.membership("y", "big", [0.6])[0] == pytest.approx(0.5)
    assert m.evaluate(0.0, 0.0, 0.0) is None          # "mid" is 0 at b = 0
    y = m.evaluate(1.0, 0.0, 0.0)
    assert y is not None and y > 0.5
    assert m.evaluate(0.0, 5.0, 0.0) < 0.5
    x = np.linspace(0, 1, 50)
    out = m.evaluate_many(x, 10 * x, 2 * x - 1)
    assert out.shape == (50,)


@pytest.mark.parametrize("n", [1, 2, 7, 16])
def test_every_output_size_up_to_sixteen_terms(n):
    peaks = np.linspace(0.0, 1.0, n)
    w = 1.0 / max(n - 1, 1)
    terms = {f"t{k}": (max(p - w, 0.0), p, min(p + w, 1.0)) for k, p in enumerate(peaks)}
    m = tw.fuzzy.Mamdani(inputs=[("x", (0.0, 1.0), terms)], output=("y", (0.0, 1.0), terms),
                         rules=[((f"t{k}",), f"t{k}") for k in range(n)])
    x = np.linspace(0, 1, 101)
    y = m.evaluate_many(x)
    if n == 1:
        # One term (0, 0, 1) clipped at 1 − x: its centroid 1/3 at x = 0, rising towards 1/2
        # as the clip flattens it, nothing fires at x = 1.
        assert abs(y[0] - 1 / 3) < 1e-15 and np.isnan(y[-1])
        assert np.all(np.diff(y[:-1]) > 0) and np.all(y[:-1] < 0.5)
    else:
        # Identity rules over a triangular partition: the centroid stays within a
        # half-width of the input.
        assert np.all(np.abs(y - x) < w)
        assert m.evaluate(1.0) is not None


def test_membership_and_output_membership(paper2):
    x = np.linspace(-1, 1, 5)
    assert paper2.membership("velocity", "S", x).tolist() == [0.0, 0.0, 1.0, 0.0, 0.0]
    t = paper2.trace(0.0, -0.8)
    mu = paper2.output_membership(t["levels"], [0.0, 0.5, 1.0])
    assert mu.tolist() == [t["levels"]["small"], t["levels"]["medium"], 0.0]
    assert paper2.output_membership([0.6, 0.4, 0.0], [0.0]).tolist() == [0.6]


def test_reprs_and_properties(paper2, design):
    assert "paper_two_input" in repr(paper2)
    assert paper2.input_names == ["error", "velocity"]
    assert paper2.defuzzifier == "centroid" and paper2.and_ == "min"
    assert design.paper is None
    assert design.output[0] == "dkp"
    assert design == tw.fuzzy.Mamdani(design.inputs, design.output, design.rules)
    assert design != paper2
    assert len(paper2.rules) == 8


def test_nan_inputs_never_give_nan(paper2, design):
    for m in (paper2, design):
        assert m.evaluate(float("nan"), float("nan")) is None
        assert m.with_options(no_rule=0.25).evaluate(float("nan"), 0.0) == 0.25
    assert not math.isnan(paper2.evaluate(float("inf"), 1.0))


def test_an_endless_or_huge_fuzzy_file_is_refused_while_reading(tmp_path):
    with pytest.raises(ValueError, match="/dev/zero is longer than 1048576 bytes"):
        tw.fuzzy.load("/dev/zero")
    big = tmp_path / "big.fll"
    with open(big, "wb") as f:
        f.truncate(200_000_000)
    with pytest.raises(ValueError, match="longer than 1048576 bytes"):
        tw.fuzzy.load(big)
