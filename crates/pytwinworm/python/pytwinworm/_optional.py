"""Imports of the optional extras, with a message that names the extra to install."""

from __future__ import annotations

from typing import Any


def pandas() -> Any:
    """The pandas module (extra ``pandas``)."""
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "to_pandas() needs pandas: pip install 'pytwinworm[pandas]'"
        ) from e
    return pd


def pyplot() -> Any:
    """matplotlib.pyplot (extra ``plot``)."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "pytwinworm.plot needs matplotlib: pip install 'pytwinworm[plot]'"
        ) from e
    return plt
