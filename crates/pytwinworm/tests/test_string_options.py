"""Every string option is read one way: ASCII case ignored, ``_`` read as ``-``, and any other
value a ValueError that names the argument and lists the allowed values.

The regression: ``tw.sweep([{"pdf.pole": 40}], plant="Compliant")``, or ``plant="bogus"``,
ran the rigid wheel without a word.
"""

from __future__ import annotations

import functools
import re
from typing import Any, Callable, List, Tuple

import pytest

import pytwinworm as tw
from pytwinworm import design_sweep

SMALL = {"targets_per_class": 1, "repeats": 1, "progress": False}


def test_a_design_sweep_runs_the_plant_it_is_given_in_any_case():
    options = dict(SMALL, design="true")
    rigid = tw.sweep([{"pdf.pole": 40.0}], plant="rigid", **options)
    compliant = tw.sweep([{"pdf.pole": 40.0}], plant="compliant", **options)
    capital = tw.sweep([{"pdf.pole": 40.0}], plant="Compliant", **options)
    assert capital.equals(compliant)
    assert not capital.equals(rigid)
    assert design_sweep._build({}, {"plant": "COMPLIANT"}, "d")["plant"].compliant


@pytest.mark.parametrize("plant", ["bogus", "both", "", "compliant drive"])
def test_a_design_sweep_refuses_a_plant_it_does_not_know(plant):
    with pytest.raises(ValueError, match=r'^plant: expected one of "rigid", "compliant", got'):
        tw.sweep([{"pdf.pole": 40.0}], plant=plant, **SMALL)


@functools.lru_cache(maxsize=None)
def small_table() -> tw.Table:
    return tw.run_table(design=None, **SMALL)


def sweep_frame() -> Any:
    pd = pytest.importorskip("pandas")
    return pd.DataFrame({"pdf.pole": [40.0], "fuzzy2.gain_step": [0.01], "controller": ["pd"],
                         "class": ["random"], "mean_abs": [1.0]})


#: Per string option: a call with the option set to a value, the argument the message names,
#: the allowed values, and whether only strings reach the option (the others also take
#: objects, a Plant or an executor, and name a wrong type their own way).
OPTIONS: List[Tuple[str, Callable[[Any], Any], str, List[str], bool]] = [
    ("run_table plant", lambda v: tw.run_table(v, design=None, **SMALL), "plant",
     ["rigid", "compliant", "both"], False),
    ("run_table design", lambda v: tw.run_table(design=v, **SMALL), "design",
     ["identified", "true"], False),
    ("run_table compliance_filter",
     lambda v: tw.run_table(compliance_filter=v, design=None, **SMALL), "compliance_filter",
     ["none", "notch", "lag"], True),
    ("sweep plant", lambda v: tw.sweep([{}], plant=v, **SMALL), "plant",
     ["rigid", "compliant"], False),
    ("sweep executor", lambda v: tw.sweep([{}], executor=v, **SMALL), "executor", ["ray"],
     False),
    ("sweep_paper axes", lambda v: tw.sweep_paper(v, targets_per_class=1, repeats=1, seeds=1,
                                                  steps=1),
     "axes[0]", list(tw.vocabulary.AXES), False),
    ("sweep_paper values key",
     lambda v: tw.sweep_paper(values={v: [1.0]}, targets_per_class=1, repeats=1, seeds=1),
     "values key", list(tw.vocabulary.AXES), True),
    ("Plant model", lambda v: tw.Plant(model=v), "model",
     ["karnopp", "stribeck", "lugre", "frictionless"], True),
    ("Plant.static_friction worm", lambda v: tw.Plant().static_friction(1.0, v), "worm",
     ["A", "B"], True),
    ("Plant.class_targets", lambda v: tw.Plant().class_targets(v, 2), "position_class",
     list(tw.vocabulary.CLASSES), True),
    ("Table.get class", lambda v: small_table().get(v, "pd"), "position_class",
     list(tw.vocabulary.CLASSES), True),
    ("Table.get controller", lambda v: small_table().get("random", v), "controller",
     list(tw.vocabulary.CONTROLLERS), True),
    ("sweep_heatmap controller",
     lambda v: tw.plot.sweep_heatmap(sweep_frame(), "pdf.pole", "fuzzy2.gain_step",
                                     controller=v),
     "controller", list(tw.vocabulary.CONTROLLERS), True),
    ("sweep_heatmap position_class",
     lambda v: tw.plot.sweep_heatmap(sweep_frame(), "pdf.pole", "fuzzy2.gain_step",
                                     position_class=v),
     "position_class", list(tw.vocabulary.CLASSES), True),
]


#: Each option with each wrong value that reaches its string check: not a name, and (for the
#: options that take only strings) not a string.
CASES = [(o, bad) for o in OPTIONS for bad in ("bogus", "rigid wheel", "", 5, 1.5)
         if isinstance(bad, str) or o[4]]


@pytest.mark.parametrize("option,bad", CASES, ids=[f"{o[0]}-{b!r}" for o, b in CASES])
def test_an_unknown_value_names_the_argument_and_every_allowed_value(option, bad):
    _label, call, argument, allowed, _only_strings = option
    with pytest.raises(ValueError) as e:
        call(bad)
    message = str(e.value)
    assert message.startswith(f"{argument}: expected one of "), message
    assert all(f'"{name}"' in message for name in allowed), message


def test_every_option_ignores_case_and_reads_underscores_as_dashes():
    plant = tw.Plant()
    assert tw.Plant(model="LuGre").model == "lugre"
    assert tw.Plant(model="FRICTIONLESS") == tw.Plant(model="frictionless")
    assert plant.static_friction(1.0, "b") == plant.static_friction(1.0, "B")
    assert plant.class_targets("Friction_Increase", 3) == plant.class_targets(
        "friction-increase", 3)
    table = tw.run_table("RIGID", design=None, **SMALL)
    assert table == tw.run_table("rigid", design=None, **SMALL)
    assert table.get("Friction_Decrease", "PDF") is table.get("friction-decrease", "pdf")
    true = tw.run_table(design="TRUE", **SMALL)
    assert true == tw.run_table(design="true", **SMALL)
    assert tw.vocabulary.choose("axes", "Dead_Band", tw.vocabulary.AXES) == "dead-band"


def test_the_one_rule_is_the_native_one():
    # The Python package asks the Rust rule (convert::choice), so both read alike.
    assert tw.vocabulary.choose("x", "Mesh_Stiffness", ["mesh-stiffness"]) == "mesh-stiffness"
    with pytest.raises(ValueError, match=re.escape('x: expected one of "a", "b", got "c"')):
        tw._pytwinworm.choose("x", "c", ["a", "b"])
    with pytest.raises(ValueError, match=re.escape('x: expected one of "a", got bytes')):
        tw.vocabulary.choose("x", b"a", ["a"])
