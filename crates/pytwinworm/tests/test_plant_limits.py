"""A ``Plant`` is validated by the laboratory's own rules, and its errors name the keyword the
user gave.

The regressions: ``Plant(inertia=1e308)`` was accepted although a model file with that
inertia is refused; ``Plant(period=1e9)`` said ``lugre_substep``, and
``Plant(encoder_noise=1e300)`` was accepted and then failed in the fault monitor, under the
monitor's ``noise_counts``.
"""

from __future__ import annotations

import re

import pytest

import pytwinworm as tw

LIMITS = tw.parameter_limits()


def model_file_with(key: str, value: float) -> str:
    """The model file of the default plant with one top-level number changed."""
    text = tw.Model.of_plant(tw.Plant()).to_toml()
    changed, n = re.subn(rf"(?m)^{key} = .*$", f"{key} = {value!r}", text)
    assert n == 1, text
    return changed


@pytest.mark.parametrize("inertia", [1e-5, 1e-4, 1.62, 1e4, 1.0001e4, 1e308])
def test_a_plant_refuses_every_inertia_a_model_file_refuses(inertia):
    try:
        tw.Model.from_toml(model_file_with("inertia", inertia))
        file_ok = True
    except ValueError:
        file_ok = False
    try:
        plant = tw.Plant(inertia=inertia)
    except ValueError as e:
        if not file_ok:
            lo, hi, unit = LIMITS["inertia"]
            assert str(e).startswith("inertia = "), e
            assert str(e).endswith(f"is out of range (valid: {lo:g} to {hi:g} {unit})"), e
        else:
            # The plant's own rules may refuse more (1e-4 kg·m² is too light for the default
            # LuGre sub-step), and say so.
            assert "inertia" in str(e), e
    else:
        assert file_ok, inertia
        # A plant accepted writes a model file that reads back.
        model = tw.Model.of_plant(plant)
        assert tw.Model.from_toml(model.to_toml()) == model


def test_the_friction_range_of_a_model_file_holds_for_a_plant():
    lo, hi, unit = LIMITS["friction torque"]
    preload = tw.Plant().preload_drag
    # The model file folds the preload drag into each profile's mean.
    assert tw.Plant(static_friction_a=hi - preload - 1.0).static_friction_a[0] > 0
    for kw, named in (({"static_friction_a": 1e300}, "static_friction_a mean + preload_drag"),
                      ({"static_friction_b": hi}, "static_friction_b mean + preload_drag"),
                      ({"preload_drag": hi},
                       "static_friction_a mean + preload_drag")):
        with pytest.raises(ValueError) as e:
            tw.Plant(**kw)
        assert str(e.value).startswith(f"{named} = "), e.value
        assert f"(valid: {lo:g} to {hi:g} {unit})" in str(e.value), e.value


def test_a_long_period_names_the_period():
    for period in (1e9, 0.05):
        with pytest.raises(ValueError) as e:
            tw.Plant(period=period)
        assert str(e.value).startswith("period/lugre_substep: "), e.value
    # The same rule with a sub-step that fits: accepted.
    assert tw.Plant(period=0.05, lugre_substep=0.05 / 4000).period == 0.05


def test_a_stiff_bristle_names_what_it_is_too_stiff_for():
    with pytest.raises(ValueError) as e:
        tw.Plant(lugre_stiffness=1e12)
    assert str(e.value).startswith("lugre_substep "), e.value
    assert "lugre_stiffness" in str(e.value), e.value


def test_encoder_noise_names_itself_and_its_range():
    lo, hi, unit = LIMITS["encoder_noise"]
    assert (lo, unit) == (0.0, "counts")
    with pytest.raises(ValueError) as e:
        tw.Plant(encoder_noise=1e300)
    assert str(e.value) == f"encoder_noise = 1e300 is out of range (valid: {lo:g} to {hi:g} counts)"
    assert "noise_counts" not in str(e.value)
    # The largest noise accepted is one the fault monitor takes.
    noisy = tw.Plant(encoder_noise=hi)
    assert noisy.fault_monitor()["model"]["noise_counts"] == 5 * hi
