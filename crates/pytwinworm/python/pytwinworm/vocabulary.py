"""The names every layer of the package shares, and the one check of a string option.

This module is the bottom of the package: it imports only the native module. The lists come
from the Rust crates that define them (the native module's constants), in table order, so
Python never spells a name the crates do not know; :func:`choose` is how every string option
of the Python API is read.
"""

from __future__ import annotations

from typing import Any, Sequence

from . import _pytwinworm as _native

__all__ = ["AXES", "CLASSES", "CONTROLLERS", "PLANTS", "STATS", "choose"]

#: Position classes of Table 1, in table order.
CLASSES = tuple(_native.POSITION_CLASSES)
#: Controllers, in table order.
CONTROLLERS = tuple(_native.CONTROLLERS)
#: The statistics of each row of a Table 1 (counts, except ``within_one`` in [0, 1] and
#: ``mean_settling`` in s).
STATS = tuple(_native.TABLE_STATS)
#: The simulated plants of ``twinworm reproduce --plant``, in its order; ``"both"`` (its
#: default) runs them all.
PLANTS = tuple(_native.PLANTS)
#: The axes of the sensitivity sweep (:func:`pytwinworm.sweep_paper`), in table order.
AXES = tuple(a["name"] for a in _native.sweep_axes())


def choose(argument: str, value: Any, allowed: Sequence[str]) -> str:
    """The name among ``allowed`` that the string option ``value`` names, matched as every
    string option is: ASCII case ignored, ``_`` read as ``-`` (``"Friction_Increase"`` is
    ``"friction-increase"``).

    Raises:
        ValueError: naming ``argument`` and the allowed values, for a value that is not a
            string or names none of them.

    >>> choose("position_class", "Friction_Increase", CLASSES)
    'friction-increase'
    >>> choose("plant", "stiff", PLANTS)
    Traceback (most recent call last):
    ...
    ValueError: plant: expected one of "rigid", "compliant", got "stiff"
    """
    return _native.choose(argument, value, list(allowed))
