"""twinworm from Python: fuzzy adjustable PD control of an antibacklash twin-worm index table.

The Rust crates do the work (``twinworm-fuzzy``, ``twinworm-plant``, ``twinworm-control``);
this package gives them numpy arrays in and out:

- :mod:`pytwinworm.fuzzy`: Mamdani systems with an exact centroid, the paper's rule bases;
- :class:`Plant` (every parameter by keyword; ``Plant(compliant=True, ...)`` the compliant
  three-body drive), the controllers :class:`PD`, :class:`Fuzzy1`, :class:`Fuzzy2`,
  :class:`PDF`, and :func:`simulate`, which returns a :class:`Trace`;
- :func:`run_table`: the paper's Table 1 on the simulator, as a :class:`Table`;
- :func:`sweep` and :func:`grid`: design sweeps, Table 1 per design on threads, processes,
  Dask or Ray, as a tidy DataFrame (:mod:`pytwinworm.design_sweep`);
- :func:`sweep_paper`: the sensitivity of Table 1 to the plant, the lab's sweep over PDF's
  pole, the mesh stiffness, the dead band and ``T_d/T_s``, beside the paper's figures (a
  DataFrame with pandas; :mod:`pytwinworm.sensitivity`);
- :func:`identify`: system identification on the simulator, the identified :class:`Model`;
- :func:`read_mcap`: the MCAP logs (``mcap=`` of ``simulate``, ``run_table``, ``identify``);
- :class:`Board` (:mod:`pytwinworm.board`): a board through its link, which ``simulate``,
  ``identify`` and ``run_table`` take wherever they take a ``Plant``; its failures are
  :class:`BoardError`;
- :mod:`pytwinworm.plot` (extra ``plot``): the figures; ``python -m pytwinworm report OUTDIR``.

Units are SI at the worm wheel (rad, rad/s, N·m, s). Bad arguments raise ``ValueError``
naming the argument (an unknown keyword, as in any Python call, ``TypeError``); a string
option names one of its allowed values, ASCII case ignored and ``_`` read as ``-``
(:func:`pytwinworm.vocabulary.choose`), or is a ``ValueError`` listing them. No Rust panic
reaches Python. Every object pickles (but a live ``Board``); long calls release the GIL.

The modules are layered, each importing only those below it: :mod:`pytwinworm.vocabulary`
(the shared names); the data classes and the board (:mod:`~pytwinworm.sim`,
:mod:`~pytwinworm.experiment`, :mod:`~pytwinworm.sensitivity`, :mod:`~pytwinworm.identify`,
:mod:`~pytwinworm.telemetry`, :mod:`~pytwinworm.board`); :mod:`pytwinworm.design_sweep`;
:mod:`pytwinworm.plot`; :mod:`pytwinworm.report`.

>>> import pytwinworm as tw
>>> t = tw.simulate(tw.Plant(), tw.Fuzzy2(), target=1.0, duration=1.5, seed=1)
>>> abs(t.final_error) <= 1
True
"""

from __future__ import annotations

import abc

from . import _pytwinworm
from . import fuzzy, vocabulary
from ._pytwinworm import PD, PDF, Fuzzy1, Fuzzy2, Plant
from ._pytwinworm import parameter_limits
from .board import Board, BoardError
from .experiment import Table, Tables, run_table
from .identify import Identification, Model, identify, identify_mcap
from .sim import Trace, simulate, step_info
from .sensitivity import sweep_paper
from .design_sweep import grid, sweep
from .telemetry import Log, read_mcap
# The figures last: importing them registers what Table.plot() and Trace.plot() draw.
from . import plot

__version__: str = _pytwinworm.__version__


class Controller(abc.ABC):
    """Any of the controller configurations (:class:`PD`, :class:`Fuzzy1`,
    :class:`Fuzzy2`, :class:`PDF`), for ``isinstance`` checks.

    >>> isinstance(tw.Fuzzy2(), tw.Controller), isinstance(tw.Plant(), tw.Controller)
    (True, False)
    """


for _cls in (PD, Fuzzy1, Fuzzy2, PDF):
    Controller.register(_cls)
del _cls

__all__ = [
    "Board",
    "BoardError",
    "PD",
    "PDF",
    "Controller",
    "Fuzzy1",
    "Fuzzy2",
    "Identification",
    "Log",
    "Model",
    "Plant",
    "Table",
    "Tables",
    "Trace",
    "__version__",
    "fuzzy",
    "grid",
    "identify",
    "identify_mcap",
    "parameter_limits",
    "plot",
    "read_mcap",
    "run_table",
    "simulate",
    "step_info",
    "sweep",
    "sweep_paper",
    "vocabulary",
]
