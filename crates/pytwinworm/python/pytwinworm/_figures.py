"""The figures behind the data classes' ``plot()`` methods, looked up by name.

:mod:`pytwinworm.plot` sits on top of the package: it imports the data classes it draws. So
that :meth:`pytwinworm.Table.plot` and :meth:`pytwinworm.Trace.plot` reach its functions
without importing it (which would close an import circle), ``plot`` registers them here when
it is imported, and the package's ``__init__`` always imports it. This module imports
nothing of the package.
"""

from __future__ import annotations

from typing import Any, Callable, Dict

_DRAW: Dict[str, Callable[..., Any]] = {}


def register(name: str, draw: Callable[..., Any]) -> None:
    """Makes ``draw`` the function :func:`draw` calls for the figure ``name``."""
    _DRAW[name] = draw


def draw(name: str, *args: Any, **kwargs: Any) -> Any:
    """Draws the figure ``name`` with the function registered for it.

    Raises:
        RuntimeError: nothing is registered under ``name`` (``pytwinworm.plot`` was not
            imported, which ``import pytwinworm`` always does).
    """
    try:
        figure = _DRAW[name]
    except KeyError:
        raise RuntimeError(f"no figure {name!r}: pytwinworm.plot registers it when imported "
                           "(import pytwinworm)") from None
    return figure(*args, **kwargs)
