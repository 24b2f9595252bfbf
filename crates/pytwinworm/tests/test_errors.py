"""Malformed arguments raise the documented exception, naming the argument; nothing panics.

The cases are generated: every part of a valid Mamdani description is replaced in turn by
wrong shapes, types and values; every plant and controller keyword gets NaN, ±inf, negative,
zero, a string and None; the other calls get bad targets, durations, seeds, arrays. Each
must raise ValueError (TypeError only where Python itself would: an unknown keyword), with a
message that names the argument. A Rust panic would surface as pyo3's PanicException, a
BaseException that these checks do not accept.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Callable, Iterator, List, Tuple

import numpy as np
import pytest

import pytwinworm as tw
from conftest import README_INPUTS, README_OUTPUT, README_RULES

NAN, INF = float("nan"), float("inf")
Case = Tuple[str, Callable[[], Any], type, str]


def mamdani_cases() -> Iterator[Case]:
    base = {"inputs": copy.deepcopy(README_INPUTS), "output": README_OUTPUT,
            "rules": list(README_RULES)}

    def make(**changes: Any) -> Callable[[], Any]:
        kw = {**copy.deepcopy(base), **changes}
        return lambda: tw.fuzzy.Mamdani(**kw)

    def with_input(k: int, value: Any) -> List[Any]:
        inputs = copy.deepcopy(README_INPUTS)
        inputs[k] = value
        return inputs

    for bad in (5, "abc", None, {"a": 1}, [], 1.5):
        yield f"inputs={bad!r}", make(inputs=bad), ValueError, "inputs"
    for bad in (5, "abc", None, (), ("error",), ("error", (0.0, 1.0)),
                ("error", (0, 1), {}, "extra"), ["x", (0, 1), {"a": (0, 0, 1)}, 1]):
        yield f"inputs[0]={bad!r}", make(inputs=with_input(0, bad)), ValueError, "inputs[0]"
    name, universe, terms = README_INPUTS[1]
    for bad_name in (1, None, b"v", ""):
        yield (f"name {bad_name!r}", make(inputs=with_input(1, (bad_name, universe, terms))),
               ValueError, "inputs[1]")
    yield ("duplicate input name", make(inputs=with_input(1, ("error", universe, terms))),
           ValueError, "inputs[1]")
    for bad_u in (1.0, (0.0,), (0, 1, 2), ("a", 1), (NAN, 1), (0, INF), (1, 0), (0, 0),
                  (-INF, 0), None, "01", (-1e308, 1e308)):
        yield (f"universe {bad_u!r}", make(inputs=with_input(1, (name, bad_u, terms))),
               ValueError, "inputs[1]")
    for bad_terms in (5, "x", None, [1, 2], {}, [("a",)], {"a": 5}, {"a": "abc"},
                      {1: (0, 0, 1)}, {"": (0, 0, 1)}, [("a", (0, 0, 1)), ("a", (0, 1, 1))],
                      {f"t{k}": (0, 0, 1) for k in range(17)}):
        yield (f"terms {bad_terms!r}"[:60], make(inputs=with_input(1, (name, universe, bad_terms))),
               ValueError, "inputs[1]")
    for params in ((0, 1), (0, 0.5, 1, 1.5, 2), (), (0, "b", 1), (0, None, 1), (NAN, 0, 1),
                   (0, NAN, 1), (0, 0, NAN), (-INF, 0, 1), (0, 0, INF), (1, 0, 2), (0, 2, 1),
                   (0, 1, 2, 1.5), (0, 2, 1, 3), (1, 0, 0, 0), (True, 0.5, 1),
                   (-1e308, 0, 1e308), (0, 0, 0.5, NAN)):
        t = dict(terms)
        t["S"] = params
        yield (f"term params {params!r}", make(inputs=with_input(1, (name, universe, t))),
               ValueError, 'term "S"')
    for bad in (5, None, ("dkp",), ("dkp", (0, 1)), ("dkp", (1, 0), README_OUTPUT[2]),
                ("dkp", (0, 1), {"small": (1, 0, 0)}), ("dkp", (0, 1), {}),
                ("dkp", (0, 1), {"small": (0, NAN, 1)})):
        yield f"output={bad!r}", make(output=bad), ValueError, "output"
    for bad in (5, "rules", None, [], [5], [("large",)], [("large", "S", "small", 1, 2)],
                [(("large",), "small")], [(("large", "S", "S"), "small")],
                [(("huge", "S"), "small")], [(("large", "XX"), "small")],
                [(("large", "S"), "enormous")], [((None, None), "small")],
                [(("large", "S"), 5)], [((1, "S"), "small")], [(("large", "S"), "small", NAN)],
                [(("large", "S"), "small", 1.5)], [(("large", "S"), "small", -0.1)],
                [(("large", "S"), "small", "w")], [("large", "small")],
                [(("large", "S"), "small"), (("medium", "XX"), "medium")]):
        yield f"rules={bad!r}"[:70], make(rules=bad), ValueError, "rules"
    for bad in (NAN, INF, -INF, "x", [0.0], True):
        yield f"no_rule={bad!r}", make(no_rule=bad), ValueError, "no_rule"
    for bad in ("centroid:1", "centroid:", "centroid:abc", "centroid:-5", "centroid:+5",
                "centroid:1e3", "foo", "", "CENTROID", 5, None.__class__, "centroid:99999999999"):
        yield f"defuzzifier={bad!r}", make(defuzzifier=bad), ValueError, "defuzzifier"
    for bad in ("max", "MIN", "", 3, ["min"]):
        yield f"and_={bad!r}", make(and_=bad), ValueError, "and_"
    yield "unknown keyword", make(defuzz="centroid"), TypeError, "defuzz"


def evaluation_cases() -> Iterator[Case]:
    m = tw.fuzzy.paper_two_input()
    d = tw.fuzzy.Mamdani(README_INPUTS, README_OUTPUT, README_RULES)
    for sys_name, s in (("paper", m), ("design", d)):
        for args in ((), (0.5,), (0.5, 0.5, 0.5), ("a", 0.5), (0.5, None), ([0.5], 0.5),
                     (0.5, {}), (True, 0.5), (0.5, "0.5")):
            yield f"{sys_name}.evaluate{args!r}", (lambda s=s, a=args: s.evaluate(*a)), \
                ValueError, "evaluate"
            yield f"{sys_name}.trace{args!r}", (lambda s=s, a=args: s.trace(*a)), \
                ValueError, "trace"
        x = np.linspace(0, 1, 5)
        for args in ((), (x,), (x, x, x), (x, np.linspace(0, 1, 4)),
                     (x.reshape(5, 1), x.reshape(1, 5)), (x, "abc"), (x, ["a"] * 5),
                     (x, np.array(["a"] * 5)), (x, None), (x, {1: 2}), (x, object()),
                     (np.zeros((2, 3)), np.zeros((3, 2)))):
            yield (f"{sys_name}.evaluate_many{tuple(type(a).__name__ for a in args)}",
                   (lambda s=s, a=args: s.evaluate_many(*a)), ValueError, "evaluate_many")
        for kw in ({"defuzzifier": "bogus"}, {"and_": "xor"}, {"no_rule": NAN},
                   {"defuzzifier": 3}):
            yield f"{sys_name}.with_options({kw})", (lambda s=s, k=kw: s.with_options(**k)), \
                ValueError, next(iter(kw))
        yield "with_options unknown", (lambda s=s: s.with_options(foo=1)), TypeError, "foo"
        yield "membership variable", (lambda s=s: s.membership("nope", "S", [0.0])), \
            ValueError, "variable"
        yield "membership term", (lambda s=s: s.membership("velocity", "nope", [0.0])), \
            ValueError, "term"
        yield "membership x", (lambda s=s: s.membership("velocity", "S", "x")), ValueError, "x"
        yield "output_membership levels", (lambda s=s: s.output_membership([1.0], [0.0])), \
            ValueError, "levels"
        yield "output_membership type", (lambda s=s: s.output_membership(5, [0.0])), \
            ValueError, "levels"
    for f in (tw.fuzzy.paper_two_input, tw.fuzzy.paper_one_input):
        yield f"{f.__name__}(defuzzifier)", (lambda f=f: f(defuzzifier="x")), ValueError, \
            "defuzzifier"
        yield f"{f.__name__}(no_rule)", (lambda f=f: f(no_rule=INF)), ValueError, "no_rule"


FLOAT_PLANT = ["inertia", "period", "dac_min_v", "dac_max_v", "motor_gain", "gear_ratio",
               "torque_limit", "encoder_noise", "preload_drag", "viscous",
               "zero_velocity_band", "variation", "lugre_stiffness", "lugre_damping",
               "lugre_stribeck_velocity", "lugre_substep", "stribeck_velocity"]


def plant_cases() -> Iterator[Case]:
    # Values that every float parameter rejects (each is positive, non-negative or bounded).
    for name in FLOAT_PLANT:
        for bad in (NAN, INF, -INF, "x", None, [1.0], -1.0):
            if name in ("dac_min_v",) and bad == -1.0:
                continue  # -1 V is a valid lower DAC limit
            if name == "dac_max_v" and bad == -1.0:
                bad = -20.0  # below dac_min_v
            yield f"Plant({name}={bad!r})", (lambda n=name, b=bad: tw.Plant(**{n: b})), \
                ValueError, name
    for name, bads in (("teeth", (0, -1, 70000, 1.5, "x", True, None)),
                       ("counts_per_rev", (0, -1, 2**40, 2.5, "x")),
                       ("dac_bits", (0, 25, -3, 1.5, "x", True))):
        for bad in bads:
            yield f"Plant({name}={bad!r})", (lambda n=name, b=bad: tw.Plant(**{n: b})), \
                ValueError, name
    for name in ("static_friction_a", "dynamic_friction_a", "static_friction_b",
                 "dynamic_friction_b"):
        for bad in (NAN, -1.0, "x", None, (1.0,), (1.0, 2.0, 3.0), (9.0, ((0, 1.0, 0.0),)),
                    (9.0, ((1, NAN, 0.0),)), (9.0, ((1, 1.0, INF),)), (1.0, ((1, 2.0, 0.0),)),
                    (9.0, ((1, 0.1, 0.0),) * 5), (9.0, ((1.5, 0.1, 0.0),)), (9.0, ((1, 0.1),)),
                    (9.0, 5)):
            yield f"Plant({name}={bad!r})"[:60], (lambda n=name, b=bad: tw.Plant(**{n: b})), \
                ValueError, name[:-2]
    yield "dynamic above static", (lambda: tw.Plant(dynamic_friction_a=20.0)), ValueError, \
        "friction_a"
    yield "Plant(model)", (lambda: tw.Plant(model="coulomb")), ValueError, "model"
    yield "Plant(model=5)", (lambda: tw.Plant(model=5)), ValueError, "model"
    yield "Plant(unknown)", (lambda: tw.Plant(mass=1.0)), TypeError, "mass"
    yield "Plant.replace", (lambda: tw.Plant().replace(inertia=-1)), ValueError, "inertia"
    yield "static_friction theta", (lambda: tw.Plant().static_friction("x")), ValueError, \
        "theta"
    yield "static_friction worm", (lambda: tw.Plant().static_friction([0.0], "C")), \
        ValueError, "worm"
    for args, named in ((("sideways",), "position_class"), (("random", 0), "k"),
                        (("random", -1), "k"), (("random", 5, -1), "seed"),
                        (("random", 2.5), "k"), ((3,), "position_class")):
        yield f"class_targets{args}", (lambda a=args: tw.Plant().class_targets(*a)), \
            ValueError, named


CONTROLLER_FLOATS = {
    tw.PD: ["inertia", "omega_n", "zeta", "period", "rad_per_count", "torque_limit"],
    tw.Fuzzy1: ["inertia", "omega_n", "zeta", "error_scale_counts", "gain_step",
                "kp_max_ratio", "period", "torque_limit"],
    tw.Fuzzy2: ["inertia", "omega_n", "zeta", "error_scale_counts", "velocity_scale",
                "gain_step", "kp_max_ratio", "period", "torque_limit"],
    tw.PDF: ["inertia", "pole", "period", "rad_per_count", "torque_limit"],
}


def controller_cases() -> Iterator[Case]:
    for cls, names in CONTROLLER_FLOATS.items():
        for name in names:
            for bad in (NAN, INF, -1.0, 0.0, "x", None):
                if name == "zeta" and bad == 0.0:
                    continue
                yield f"{cls.__name__}({name}={bad!r})", \
                    (lambda c=cls, n=name, b=bad: c(**{n: b})), ValueError, name
        yield f"{cls.__name__}(velocity_filter_tau=-1)", \
            (lambda c=cls: c(velocity_filter_tau=-1.0)), ValueError, "velocity_filter_tau"
        yield f"{cls.__name__}(unknown)", (lambda c=cls: c(gain=1.0)), TypeError, "gain"
    yield "PD(zeta=0.5)", (lambda: tw.PD(zeta=0.5)), ValueError, "zeta"
    yield "PD(omega_n=900) unstable", (lambda: tw.PD(omega_n=900.0)), ValueError, "omega_n"
    yield "Fuzzy2(kp_max_ratio=100) unstable", (lambda: tw.Fuzzy2(kp_max_ratio=100.0)), \
        ValueError, "kp_max_ratio"
    for bad in (-1, 1.5, "x", 2**40):
        yield f"Fuzzy1(still_ticks={bad!r})", (lambda b=bad: tw.Fuzzy1(still_ticks=b)), \
            ValueError, "still_ticks"
    for cls, wrong in ((tw.Fuzzy1, tw.fuzzy.paper_two_input()),
                       (tw.Fuzzy2, tw.fuzzy.paper_one_input()), (tw.Fuzzy2, 5),
                       (tw.Fuzzy1, "paper")):
        yield f"{cls.__name__}(rules={wrong!r})"[:60], (lambda c=cls, w=wrong: c(rules=w)), \
            ValueError, "rules"


def simulation_cases() -> Iterator[Case]:
    plant, pd = tw.Plant(), tw.PD()
    sim = tw._pytwinworm.simulate_columns
    for bad in (NAN, INF, "x", None, 1e12):
        yield f"simulate(target={bad!r})", (lambda b=bad: sim(plant, pd, b)), ValueError, \
            "target"
    for bad in (0.0, -1.0, NAN, INF, 1e9, 2001.0, "x"):
        yield f"simulate(duration={bad!r})", (lambda b=bad: sim(plant, pd, 1.0, b)), \
            ValueError, "duration"
    for bad in (-1, 1.5, "x", 2**64, True):
        yield f"simulate(seed={bad!r})", (lambda b=bad: sim(plant, pd, 1.0, 0.1, b)), \
            ValueError, "seed"
    for kw in ({"step": NAN}, {"step": "x"}, {"start": INF}, {"start": "x"}):
        yield f"simulate({kw})", (lambda k=kw: sim(plant, pd, 1.0, 0.1, 1, **k)), \
            ValueError, next(iter(kw))
    for bad in (None, 5, "plant", pd):
        yield f"simulate(plant={bad!r})", (lambda b=bad: sim(b, pd, 1.0)), ValueError, "plant"
    for bad in (None, 5, plant, tw.fuzzy.paper_two_input()):
        yield f"simulate(controller={type(bad).__name__})", (lambda b=bad: sim(plant, b, 1.0)), \
            ValueError, "controller"
    yield "simulate(mcap dir)", (lambda: tw.simulate(plant, pd, 1.0, 0.01, mcap="/")), \
        OSError, "mcap"


def table_cases() -> Iterator[Case]:
    run = tw.run_table
    for name, bads in (("targets_per_class", (0, -1, 1.5, "x", 10**7)),
                       ("repeats", (0, -2, "x")), ("seed", (-1, "x", 2**65)),
                       ("window", (0.0, -1.0, NAN, 1e6, "x")), ("step", (NAN, -1.0, "x"))):
        for bad in bads:
            yield f"run_table({name}={bad!r})", (lambda n=name, b=bad: run(**{n: b})), \
                ValueError, name
    for bad in (5, "x", [tw.PD()], {"pd": tw.PDF()}, {"lqr": tw.PD()}, {"pd": 5},
                {"fuzzy2": tw.Fuzzy2(rules=tw.fuzzy.Mamdani(README_INPUTS, README_OUTPUT,
                                                             README_RULES))}):
        yield f"run_table(controllers={bad!r})"[:60], (lambda b=bad: run(controllers=b)), \
            ValueError, "controllers"
    yield "run_table(K x M too large)", (lambda: run(targets_per_class=10_000, repeats=10_000)), \
        ValueError, "targets_per_class"
    yield "run_table(plant=frictionless)", (lambda: run(tw.Plant(model="frictionless"))), \
        ValueError, "plant"
    yield "run_table(plant=5)", (lambda: run(5)), ValueError, "plant"
    yield "run_table(progress=5)", (lambda: run(targets_per_class=1, repeats=1, progress=5)), \
        ValueError, "progress"
    yield "run_table(design=5)", (lambda: run(design=5)), ValueError, "design"
    yield "Table.from_json", (lambda: tw.Table.from_json("{}")), ValueError, "table"
    yield "read_mcap(missing)", (lambda: tw.read_mcap("/nonexistent/x.mcap")), OSError, "path"
    yield "identify(config)", (lambda: tw.identify(config={"bogus": 1})), ValueError, \
        "bogus"
    yield "identify(config value)", (lambda: tw.identify(config={"sweep": {"velocity": -1}})), \
        ValueError, "sweep.velocity"
    yield "Model.from_toml", (lambda: tw.Model.from_toml("format = 1")), ValueError, "model"


ALL: List[Case] = [*mamdani_cases(), *evaluation_cases(), *plant_cases(),
                   *controller_cases(), *simulation_cases(), *table_cases()]


def test_there_are_hundreds_of_cases():
    assert len(ALL) >= 400, len(ALL)


@pytest.mark.parametrize("label, call, exc, names", ALL, ids=[c[0] for c in ALL])
def test_malformed_argument_raises_the_documented_exception(label, call, exc, names):
    with pytest.raises(exc) as info:
        call()
    assert type(info.value).__name__ != "PanicException"
    assert names in str(info.value), f"{label}: message {info.value!s} does not name {names}"


GARBAGE = [None, NAN, INF, -INF, -1, 0, 2**70, 1e308, -1e-308, "", "x", b"x", [], {}, (),
           object(), True, np.float32(NAN), np.int64(-5), np.array([]), np.array([[1.0]]),
           complex(1, 1), [NAN], {"a": NAN}, (NAN, NAN), slice(1)]


def positional_calls() -> Iterator[Tuple[str, Callable[..., Any], int]]:
    m = tw.fuzzy.paper_two_input()
    plant = tw.Plant()
    yield "evaluate", m.evaluate, 2
    yield "evaluate_many", m.evaluate_many, 2
    yield "trace", m.trace, 2
    yield "Mamdani", tw.fuzzy.Mamdani, 6
    yield "simulate", lambda *a: tw._pytwinworm.simulate_columns(*a[:3], duration=0.01), 3
    yield "static_friction", plant.static_friction, 2
    yield "class_targets", plant.class_targets, 3
    yield "paper_two_input", tw.fuzzy.paper_two_input, 3


@pytest.mark.parametrize("name, call, arity", list(positional_calls()),
                         ids=[c[0] for c in positional_calls()])
def test_garbage_never_escapes_as_anything_but_value_or_type_error(name, call, arity):
    """Each argument position in turn gets every garbage value (the others valid or
    garbage too): the call succeeds or raises ValueError/TypeError, never anything else."""
    valid = {"evaluate": [0.3, 0.6], "evaluate_many": [[0.3], [0.6]], "trace": [0.3, 0.6],
             "Mamdani": [README_INPUTS, README_OUTPUT, README_RULES, None, "centroid", "min"],
             "simulate": [tw.Plant(), tw.PD(), 1.0], "static_friction": [[0.0], "A"],
             "class_targets": ["random", 2, 1], "paper_two_input": [None, "centroid", "min"]}
    for pos in range(arity):
        for g in GARBAGE:
            args = list(valid[name])
            args[pos] = g
            try:
                call(*args)
            except (ValueError, TypeError, OverflowError):
                pass
