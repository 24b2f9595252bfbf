"""Shared fixtures of the pytwinworm tests (run against the installed wheel by
scripts/wheel-test, or against a build of the working tree by scripts/python-test)."""

from __future__ import annotations

import os
import pathlib

import pytest

import pytwinworm as tw

os.environ.setdefault("MPLBACKEND", "Agg")

REPO = pathlib.Path(__file__).resolve().parents[3]

#: The example system at the top of README.md, verbatim.
README_INPUTS = [
    ("error", (0.0, 1.0), {"small": (0, 0, .5), "medium": (0, .5, 1), "large": (.5, 1, 1)}),
    ("velocity", (-1.0, 1.0), {"NL": (-1, -1, -.5), "S": (-.5, 0, .5), "PL": (.5, 1, 1)}),
]
README_OUTPUT = ("dkp", (0.0, 1.0), {"small": (0, 0, .5), "medium": (0, .5, 1)})
README_RULES = [(("large", "S"), "small"), (("medium", "PL"), "medium")]


@pytest.fixture(scope="session")
def paper2() -> tw.fuzzy.Mamdani:
    return tw.fuzzy.paper_two_input()


@pytest.fixture(scope="session")
def paper1() -> tw.fuzzy.Mamdani:
    return tw.fuzzy.paper_one_input()


@pytest.fixture()
def design() -> tw.fuzzy.Mamdani:
    return tw.fuzzy.Mamdani(inputs=README_INPUTS, output=README_OUTPUT, rules=README_RULES,
                            no_rule=None, defuzzifier="centroid")
