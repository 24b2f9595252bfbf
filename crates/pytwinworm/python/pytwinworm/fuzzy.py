"""Mamdani fuzzy systems with an exact centroid, and the paper's two rule bases.

>>> import numpy as np
>>> import pytwinworm as tw
>>> m = tw.fuzzy.Mamdani(
...     inputs=[("error", (0.0, 1.0), {"small": (0, 0, .5), "medium": (0, .5, 1), "large": (.5, 1, 1)}),
...             ("velocity", (-1.0, 1.0), {"NL": (-1, -1, -.5), "S": (-.5, 0, .5), "PL": (.5, 1, 1)})],
...     output=("dkp", (0.0, 1.0), {"small": (0, 0, .5), "medium": (0, .5, 1)}),
...     rules=[(("large", "S"), "small"), (("medium", "PL"), "medium")],
...     no_rule=None, defuzzifier="centroid")
>>> m.evaluate(0.0, 0.0) is None
True
>>> np.isnan(m.evaluate_many(np.array([0.0]), np.array([0.0])))[0]
True

The systems are evaluated by the Rust crate ``twinworm-fuzzy``: every variable and the output
are its const-generic ``Variable``/``Output`` types (up to 16 terms each), so the exact
centroid is the crate's own code, and :func:`paper_two_input` / :func:`paper_one_input` run
``twinworm_fuzzy::paper`` itself, bit for bit as in Rust.
"""

from __future__ import annotations

import os
from typing import Optional

from . import _pytwinworm as _native

Mamdani = _native.Mamdani
FuzzySystem = _native.FuzzySystem

__all__ = ["FuzzySystem", "Mamdani", "load", "paper_one_input", "paper_two_input"]


def load(path: "str | os.PathLike[str]") -> FuzzySystem:
    """Reads a fuzzy system from a MATLAB (``.fis``), IEC 61131-7 (``.fcl``) or fuzzylite
    (``.fll``) file, chosen by the extension.

    The system has any number of inputs and outputs; ``evaluate(*inputs)`` returns a tuple
    with one value per output (``None`` where no rule fired), ``evaluate_many(*arrays)`` an
    array with the outputs on a last axis (NaN where no rule fired), ``trace`` the degree of
    every conclusion, and ``save(path)`` writes it in the format of ``path``'s extension.
    Errors name the file, line and column (``ValueError``); a file longer than 1 MiB (the
    model file's limit; checked while reading, so ``/dev/zero`` fails at once) is a
    ``ValueError`` too.

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "paper.fis"
    >>> paper_two_input().save(path)
    >>> load(path).evaluate(0.5, 0.0)
    (0.5,)
    """
    return _native.load_fuzzy(os.fspath(path))


def paper_two_input(
    no_rule: Optional[float] = None,
    defuzzifier: str = "centroid",
    and_: str = "min",
) -> Mamdani:
    """The paper's two-input rule base: ``(error, velocity) -> dkp``.

    ``error`` in [0, 1] (small, medium, large), ``velocity`` in [-1, 1] (NL, NM, S, PM, PL,
    positive towards the target), ``dkp`` in [0, 1] (small, medium, large); the 8 rules of the
    paper's section 3, "no adjustment" elsewhere (``None``, or ``no_rule``). It runs the Rust
    ``twinworm_fuzzy::paper::two_input::<f64>()``.

    >>> paper_two_input().evaluate(0.5, 0.0)
    0.5
    """
    return _native.paper_two_input(no_rule, defuzzifier, and_)


def paper_one_input(
    no_rule: Optional[float] = None,
    defuzzifier: str = "centroid",
    and_: str = "min",
) -> Mamdani:
    """The paper's one-input rule base: ``error -> dkp`` (small -> large, medium -> medium,
    large -> small), running the Rust ``twinworm_fuzzy::paper::one_input::<f64>()``.

    >>> paper_one_input().evaluate(0.5)
    0.5
    """
    return _native.paper_one_input(no_rule, defuzzifier, and_)
