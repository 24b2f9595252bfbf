"""Fuzzy systems from FLL files, checked against pyfuzzylite on its own example engines.

The examples ship inside the installed ``pyfuzzylite`` package (``fuzzylite/examples``); they
are read from there at test time and never copied. Every example twinworm accepts is
evaluated by both engines at points inside the input ranges; pyfuzzylite integrates with the
midpoint rule at ``RESOLUTION`` cells, whose error is at most one cell where the output set
jumps (rectangles, binary steps) and far smaller elsewhere, so the tolerance is two cells of
the output range.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

import pytwinworm as tw

fl = pytest.importorskip("fuzzylite")

RESOLUTION = 200_000
POINTS = 40


def examples() -> list[pathlib.Path]:
    root = pathlib.Path(fl.__file__).parent / "examples"
    return sorted(root.rglob("*.fll"))


def reference(path: pathlib.Path, xs: np.ndarray) -> np.ndarray:
    """pyfuzzylite's outputs at the rows of ``xs`` (NaN where no rule fired), evaluated on
    all rows at once."""
    engine = fl.FllImporter().from_file(str(path))
    for out in engine.output_variables:
        if isinstance(out.defuzzifier, fl.IntegralDefuzzifier):
            out.defuzzifier.resolution = RESOLUTION
    for v, column in zip(engine.input_variables, xs.T):
        v.value = column
    engine.process()
    columns = [np.broadcast_to(np.asarray(o.value, dtype=float), len(xs)) for o in engine.output_variables]
    return np.stack(columns, axis=1)


def test_pyfuzzylite_examples_agree():
    files = examples()
    assert len(files) >= 40, f"pyfuzzylite ships {len(files)} examples"
    rng = np.random.default_rng(12)
    accepted, agreeing, rejected, worst = [], [], {}, (0.0, "")
    for path in files:
        try:
            system = tw.fuzzy.load(path)
        except ValueError as e:
            rejected[path.name] = str(e).split(": ", 1)[-1]
            continue
        accepted.append(path.name)
        lo = np.array([r[0] for r in system.input_ranges])
        hi = np.array([r[1] for r in system.input_ranges])
        xs = lo + (hi - lo) * rng.uniform(0.02, 0.98, size=(POINTS, len(lo)))
        ours = system.evaluate_many(*xs.T)
        theirs = reference(path, xs)
        width = np.array([r[1] - r[0] for r in system.output_ranges])
        # A Takagi-Sugeno output may declare an empty range: compare absolutely there.
        width = np.where(width > 0, width, 1.0)
        both_nan = np.isnan(ours) & np.isnan(theirs)
        diff = np.where(both_nan, 0.0, np.abs(ours - theirs))
        rel = np.nanmax(np.where(np.isnan(diff), np.inf, diff / width))
        if rel > worst[0]:
            worst = (float(rel), path.name)
        if rel <= 2.0 / RESOLUTION:
            agreeing.append(path.name)
        else:
            k = np.unravel_index(np.nanargmax(np.where(np.isnan(diff), np.inf, diff)), diff.shape)
            print(f"{path.name}: x={xs[k[0]]} ours={ours[k]} theirs={theirs[k]}")
    print(
        f"\npyfuzzylite examples: {len(files)} read, {len(accepted)} accepted, "
        f"{len(agreeing)} agreeing; largest difference {worst[0]:.3e} of the output range "
        f"({worst[1]})"
    )
    for name, why in sorted(rejected.items()):
        print(f"  not accepted: {name}: {why}")
    assert sorted(agreeing) == sorted(accepted)
    assert len(accepted) >= len(files) // 2


def test_save_and_load_give_the_same_bits(tmp_path):
    path = next(p for p in examples() if p.name == "all_terms.fll")
    system = tw.fuzzy.load(path)
    out = tmp_path / "copy.fll"
    system.save(out)
    again = tw.fuzzy.load(out)
    x = np.linspace(0.0, 6.5, 301)
    a, b = system.evaluate_many(x), again.evaluate_many(x)
    assert np.array_equal(a.view(np.uint64), b.view(np.uint64))
    assert again.to_fll() == system.to_fll()


def test_errors_name_file_line_and_column(tmp_path):
    bad = tmp_path / "bad.fll"
    bad.write_text("Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Triangel 0 0.5 1\n")
    with pytest.raises(ValueError, match=r"bad\.fll:4:11: expected a term type"):
        tw.fuzzy.load(bad)
    with pytest.raises(OSError):
        tw.fuzzy.load(tmp_path / "missing.fll")


def test_sugeno_weighted_average_by_hand(tmp_path):
    path = tmp_path / "s.fll"
    path.write_text(
        "Engine: s\n"
        "InputVariable: x\n  range: 0 1\n"
        "  term: low Triangle 0 0 1\n  term: high Triangle 0 1 1\n"
        "OutputVariable: y\n  range: 0 100\n  aggregation: none\n"
        "  defuzzifier: WeightedAverage TakagiSugeno\n  default: nan\n"
        "  term: a Constant 10\n  term: b Linear 50 5\n"
        "RuleBlock:\n  conjunction: none\n  disjunction: none\n  implication: none\n"
        "  activation: General\n"
        "  rule: if x is low then y is a\n  rule: if x is high then y is b\n"
    )
    s = tw.fuzzy.load(path)
    # x = 0.2: degrees 0.8 and 0.2; b = 50·0.2 + 5 = 15 → (0.8·10 + 0.2·15)/1 = 11.
    (y,) = s.evaluate(0.2)
    assert math.isclose(y, 11.0, rel_tol=0, abs_tol=1e-12)


def test_sampled_centroid_points_are_bounded():
    with pytest.raises(ValueError, match="1000000"):
        tw.fuzzy.paper_two_input(defuzzifier="centroid:4294967295")
    assert tw.fuzzy.paper_two_input(defuzzifier="centroid:1000000").evaluate(0.5, 0.0) is not None


def test_huge_broadcast_raises_memory_error():
    m = tw.fuzzy.paper_two_input()
    x = np.broadcast_to(0.3, (10**6, 10**6))
    with pytest.raises(MemoryError):
        m.evaluate_many(x, x)


@pytest.mark.parametrize("suffix", [".fis", ".fcl", ".fll"])
def test_mamdani_save_then_load_is_the_same_system(tmp_path, suffix):
    paper = tw.fuzzy.paper_two_input()
    path = tmp_path / f"paper{suffix}"
    paper.save(path)
    loaded = tw.fuzzy.load(path)
    assert loaded.input_names == ["error", "velocity"]
    e, v = np.meshgrid(np.linspace(0, 1, 41), np.linspace(-1, 1, 41))
    ours = loaded.evaluate_many(e, v)[..., 0]
    theirs = paper.evaluate_many(e, v)
    # Both are exact centroids of the same piecewise-linear sets; they differ by rounding.
    assert np.array_equal(np.isnan(ours), np.isnan(theirs))
    assert np.nanmax(np.abs(ours - theirs)) < 1e-14
    with pytest.raises(ValueError, match="exact centroid"):
        tw.fuzzy.paper_two_input(defuzzifier="centroid:101").save(tmp_path / "s.fll")


def test_trace_lists_conclusion_degrees(tmp_path):
    path = next(p for p in examples() if p.name == "tipper.fll" and p.parent.name == "hybrid")
    s = tw.fuzzy.load(path)
    t = s.trace(2.5, 2.5)
    assert t["inputs"] == [2.5, 2.5]
    assert t["outputs"] == s.evaluate(2.5, 2.5)
    # Rule 1 of the Mamdani block: service is poor (1) or food is rancid (1), probabilistic
    # sum: 1 + 1 - 1 = 1.
    assert t["degrees"][0] == [("mTip", "cheap", 1.0)]


def test_table1_runs_a_rule_base_read_from_a_file(tmp_path):
    """The paper's rules saved as .fis and loaded back drive fuzzy-2 to the very table of the
    built-in rules; the same file with every consequent moved to the next term does not."""
    path = tmp_path / "paper.fis"
    tw.fuzzy.paper_two_input().save(path)
    text = path.read_text()
    head, rules = text.split("[Rules]")
    moved = []
    for line in rules.splitlines():
        if "," in line:
            ante, rest = line.split(",", 1)
            out, tail = rest.strip().split(" ", 1)
            line = f"{ante}, {int(out) % 3 + 1} {tail}"
        moved.append(line)
    other = tmp_path / "moved.fis"
    other.write_text(head + "[Rules]" + "\n".join(moved) + "\n")

    def table(rules):
        controllers = None if rules is None else {"fuzzy2": tw.Fuzzy2(rules=rules)}
        return tw.run_table(controllers=controllers, targets_per_class=3, repeats=2,
                            design="true").to_json()

    built_in = table(None)
    assert table(tw.fuzzy.load(path)) == built_in
    assert table(tw.fuzzy.load(other)) != built_in


def test_a_file_system_that_is_no_rule_base_is_refused(tmp_path):
    path = tmp_path / "gauss.fll"
    path.write_text(
        "Engine: g\n"
        "InputVariable: e\n  enabled: true\n  range: 0.000 1.000\n  lock-range: true\n"
        "  term: lo Gaussian 0.000 0.300\n"
        "InputVariable: v\n  enabled: true\n  range: -1.000 1.000\n  lock-range: true\n"
        "  term: lo Gaussian -1.000 0.500\n"
        "OutputVariable: k\n  enabled: true\n  range: 0.000 1.000\n  lock-range: false\n"
        "  aggregation: Maximum\n  defuzzifier: Centroid 100\n  default: nan\n"
        "  term: lo Triangle 0.000 0.000 1.000\n"
        "RuleBlock: r\n  enabled: true\n  conjunction: Minimum\n  disjunction: Maximum\n"
        "  implication: Minimum\n  rule: if e is lo and v is lo then k is lo\n")
    system = tw.fuzzy.load(path)
    with pytest.raises(ValueError, match="rules: this file's system cannot be a rule base"):
        tw.Fuzzy2(rules=system)
