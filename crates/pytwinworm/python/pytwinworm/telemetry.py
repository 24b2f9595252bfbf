"""MCAP logs: :func:`read_mcap` returns a :class:`Log` of numpy arrays.

The logs are the ones ``twinworm`` writes (``simulate(..., mcap=path)``,
``run_table(..., mcap=path)``, ``identify(..., mcap=path)``, the CLI's ``--mcap``): protobuf
samples (or JSON ones, ``--mcap-encoding json``) and JSON messages with JSON-schema schemas for
the rest, log time = simulated time. The format is documented in ``twinworm_mcap``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import warnings
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _optional
from . import _pytwinworm as _native

#: The per-tick columns of :attr:`Log.samples`.
SAMPLE_COLUMNS = ("move", "tick", "time", "target", "counts", "position", "error_counts",
                  "error", "velocity", "torque", "p", "d", "i", "kp", "kd", "delta_kp",
                  "saturation", "worm", "fault")


@dataclasses.dataclass(frozen=True, eq=False)
class Log:
    """A twinworm MCAP log read back.

    - ``samples``: one numpy array per field of ``/twinworm/sample`` (:data:`SAMPLE_COLUMNS`),
      one entry per logged control period: ``move`` (index of the move in the log), ``tick``,
      ``time`` (s, simulated), ``counts``, ``position`` (rad), ``error`` (rad), ``torque``
      (N·m), the terms, gains, ``saturation`` (+1 upper, −1 lower, 0 none), ``worm``
      ("A", "B" or "") and ``fault`` (None or the cause);
    - ``moves``: one dict per ``/twinworm/move`` summary;
    - ``config``: the ``/twinworm/config`` message (plant, controllers, protocol, seed);
    - ``channels``: ``(topic, schema, encoding, messages, (first_ns, last_ns))``;
    - ``other``: the messages of other topics (identification), ``{topic: [(log_time_ns,
      message), ...]}``;
    - ``truncated``: why reading stopped early (a log cut short still reads), else None.

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "move.mcap"
    >>> t = tw.simulate(tw.Plant(), tw.Fuzzy2(), target=1.0, duration=0.3, seed=1, mcap=path)
    >>> log = read_mcap(path)
    >>> len(log.moves)
    1
    >>> move = log.move(0)
    >>> list(move)[:5], move["counts"].shape
    (['move', 'tick', 'time', 'target', 'counts'], (300,))
    >>> log.to_pandas().shape
    (300, 19)
    >>> log.moves_to_pandas().shape
    (1, 18)
    """

    samples: Dict[str, np.ndarray]
    moves: List[Dict[str, Any]]
    config: Optional[Dict[str, Any]]
    channels: List[Tuple[str, str, str, int, Optional[Tuple[int, int]]]]
    other: Dict[str, List[Tuple[int, Any]]]
    truncated: Optional[str]
    path: str

    def move(self, index: int) -> Dict[str, np.ndarray]:
        """The sample columns of move ``index``."""
        mask = self.samples["move"] == index
        return {k: v[mask] for k, v in self.samples.items()}

    def to_pandas(self) -> Any:
        """The samples as a ``pandas.DataFrame`` (extra ``pandas``)."""
        return _optional.pandas().DataFrame(self.samples)

    def moves_to_pandas(self) -> Any:
        """The move summaries as a ``pandas.DataFrame`` (extra ``pandas``)."""
        return _optional.pandas().DataFrame(self.moves)

    def __repr__(self) -> str:
        return (f"Log({self.path!r}: {len(self.samples['tick'])} samples, "
                f"{len(self.moves)} moves, {len(self.channels)} channels"
                + (f", truncated: {self.truncated}" if self.truncated else "") + ")")


def read_mcap(path: Union[str, "os.PathLike[str]"]) -> Log:
    """Reads a twinworm MCAP log into numpy arrays.

    Raises:
        OSError: the file cannot be read.
        ValueError: it is not an MCAP file, or a message does not decode.

    Warns:
        RuntimeWarning: the log is cut short or damaged; the messages before the damage
        are returned and ``truncated`` says where it is.

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "move.mcap"
    >>> t = tw.simulate(tw.Plant(), tw.Fuzzy2(), target=1.0, duration=0.3, seed=1, mcap=path)
    >>> log = read_mcap(path)
    >>> log  # doctest: +ELLIPSIS
    Log('...move.mcap': 300 samples, 1 moves, 4 channels)
    """
    raw = _native.read_mcap_columns(os.fspath(path))
    if raw["truncated"]:
        warnings.warn(f"{os.fspath(path)}: the log is incomplete ({raw['truncated']}); "
                      "read the messages before the damage", RuntimeWarning, stacklevel=2)
    samples = dict(raw["samples"])
    samples["worm"] = np.array(samples["worm"], dtype="<U1")
    samples["fault"] = np.array(samples["fault"], dtype=object)
    other: Dict[str, List[Tuple[int, Any]]] = {}
    # The configuration and the other topics are the file's own JSON messages, passed
    # through as written; the move summaries come decoded (`MoveMessage`) as dicts.
    for topic, t, text in raw["other"]:
        other.setdefault(topic, []).append((t, json.loads(text)))
    config = None if raw["config_json"] is None else json.loads(raw["config_json"])
    return Log(samples=samples, moves=list(raw["moves"]), config=config,
               channels=list(raw["channels"]), other=other, truncated=raw["truncated"],
               path=os.fspath(path))
