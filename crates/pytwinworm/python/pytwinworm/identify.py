"""System identification on the simulator: :func:`identify`, the identified :class:`Model`.

The experiments of ``twinworm_lab::identify`` (inertia from torque pulses of two
amplitudes, dynamic friction from slow sweeps both ways, static friction from torque ramps to
breakaway, Fourier fits by least squares) run through the same ``Hardware`` trait as on a
board; the result is the model file the controllers and Table 1 are designed from.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import os
from typing import Any, Dict, Mapping, Optional, Union

from . import _pytwinworm as _native

PathLike = Union[str, "os.PathLike[str]"]


class Model:
    """An identified (or true) model: inertia ``J`` and the four friction profiles
    ``mean + Σ a·cos(k·θ − φ)`` (preload included), as the TOML model file.

    ``inertia``, ``teeth``, ``worm_a``, ``worm_b`` and ``report`` (goodness of fit, or None)
    read the file's fields; :meth:`to_plant` puts them into a :class:`pytwinworm.Plant`.

    >>> import pathlib, tempfile
    >>> m = Model.of_plant(tw.Plant())
    >>> m
    Model(inertia=1.62000, teeth=90)
    >>> Model.from_toml(m.to_toml()) == m
    True
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "model.toml"
    >>> m.save(path)
    >>> Model.load(path) == m
    True
    >>> sorted(m.to_dict())
    ['format', 'inertia', 'teeth', 'worm_a', 'worm_b']
    >>> m.to_plant().inertia
    1.62
    >>> tf = m.to_control()
    >>> tf.input_labels, tf.output_labels
    (['torque'], ['position'])
    """

    def __init__(self, toml: str) -> None:
        self._toml = toml
        self._data: Dict[str, Any] = _native.model_dict(toml)

    @classmethod
    def from_toml(cls, text: str) -> "Model":
        """A model from the text of a model file (checked: ValueError names the field)."""
        return cls(text)

    @classmethod
    def load(cls, path: PathLike) -> "Model":
        """Reads a model file (ValueError past ``parameter_limits()["model_file_bytes"]``,
        checked while reading, so an endless stream such as a device is refused)."""
        limit = int(_native.parameter_limits()["model_file_bytes"][1])
        with open(path, "rb") as f:
            data = f.read(limit + 1)
        if len(data) > limit:
            raise ValueError(f"path: {os.fspath(path)} is longer than {limit} bytes: "
                             "not a model file")
        return cls(data.decode("utf-8"))

    @classmethod
    def of_plant(cls, plant: "_native.Plant") -> "Model":
        """The true model of a simulated plant."""
        return cls(_native.model_of_plant(plant))

    def save(self, path: PathLike) -> None:
        """Writes the model file. An existing file at ``path`` is replaced only once the new
        one is complete (it is written beside it first), so a failed save leaves it as it
        was; ``OSError`` if it cannot be written."""
        _native.save_model_file(os.fspath(path), self._toml)

    def to_toml(self) -> str:
        """The model file's text."""
        return self._toml

    def to_dict(self) -> Dict[str, Any]:
        """Every field, as the model file has them."""
        return copy.deepcopy(self._data)

    def to_plant(self, base: Optional["_native.Plant"] = None) -> "_native.Plant":
        """``base`` (default ``Plant()``) with this model's inertia and friction profiles
        (the preload drag set to 0, since the profiles include it)."""
        return _native.model_to_plant(self._toml, base if base is not None else _native.Plant())

    def to_control(self, dt: Optional[float] = None, *, counts_per_rev: Optional[int] = None
                   ) -> Any:
        """The linear part of the model as a python-control transfer function: the rigid
        wheel ``J·θ'' = T``, ``P(s) = 1/(J·s²)`` from the torque at the wheel (N·m, input
        ``torque``) to its angle (rad, output ``position``); friction, the nonlinear part,
        is left out. With ``counts_per_rev`` the output is in encoder counts
        (``P(s)·counts_per_rev/2π``); with ``dt`` (s) it is sampled with a zero-order hold
        (``control.c2d(P, dt, "zoh")``), the controllers' view at period ``dt``.

        Needs python-control (``pip install control``).
        """
        try:
            import control
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_control() needs python-control: pip install control") from e
        gain = 1.0 if counts_per_rev is None else counts_per_rev / (2.0 * math.pi)
        unit = "rad" if counts_per_rev is None else "counts"
        sys = control.tf([gain], [self.inertia, 0.0, 0.0], inputs="torque",
                         outputs="position", name=f"wheel_{unit}")
        if dt is not None:
            sys = control.c2d(sys, dt, "zoh")
        return sys

    @property
    def inertia(self) -> float:
        """Inertia at the worm wheel, kg·m²."""
        return float(self._data["inertia"])

    @property
    def teeth(self) -> int:
        return int(self._data["teeth"])

    @property
    def worm_a(self) -> Dict[str, Any]:
        """Static and dynamic friction profiles of worm A (positive torque)."""
        return self._data["worm_a"]

    @property
    def worm_b(self) -> Dict[str, Any]:
        return self._data["worm_b"]

    @property
    def report(self) -> Optional[Dict[str, Any]]:
        return self._data.get("report")

    def __reduce__(self) -> Any:
        return (Model, (self._toml,))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Model) and self._data == other._data

    def __repr__(self) -> str:
        return f"Model(inertia={self.inertia:.5f}, teeth={self.teeth})"


@dataclasses.dataclass(frozen=True)
class Identification:
    """What an identification found: the ``model`` and the inertia estimate in detail
    (``inertia`` = ``{"value", "std_error", "pairs"}``).

    >>> ident = tw.identify(seed=1, quick=True)
    >>> round(ident.model.inertia, 3), ident.inertia["pairs"]
    (1.621, 2)
    """

    model: Model
    inertia: Dict[str, Any]


def _result(data: Dict[str, Any]) -> Identification:
    return Identification(model=Model(data["model_toml"]), inertia=data["inertia"])


def identify(plant: Union[None, "_native.Plant", "_native.Board"] = None,
             seed: Optional[int] = None, *,
             config: Optional[Mapping[str, Any]] = None,
             mcap: Optional[PathLike] = None, quick: bool = False) -> Identification:
    """Identifies the simulated ``plant`` (default ``Plant()``) with the three experiments.

    ``config`` overrides fields of ``twinworm_lab::identify::Config`` for the plant,
    nested as its JSON: e.g. ``{"sweep": {"velocity": 0.2}, "pulse": {"positions": 2}}``.
    ``mcap`` logs every period of the experiments (and the model) to that file. The GIL is
    released; on the default plant it takes a few seconds. On ``Plant(compliant=True)`` the
    same experiments run on the compliant drive (``identify::run_on_compliant_sim``); with
    its motor encoder (``motor_counts_per_rev > 0``, the default) the drive is identified
    too, and ``model.to_dict()["drive"]`` holds it (``to_plant(base)`` applies it). Without
    one the model is the rigid one, and ``to_plant(plant)`` keeps the plant's drive. The log
    holds the drive's run as well, so ``identify_mcap`` replays all of it.

    ``seed`` (default 1) seeds the simulated plant. ``quick=True`` takes the short
    configuration (``identify::Config::quick``: fewer pulses, sweeps and ramps, as ``twinworm
    board identify --quick``) before ``config`` is applied.

    On a :class:`pytwinworm.Board` the board runs every experiment as a job (the lab's
    ``identify::run_on`` on the board's rig, as ``twinworm board identify``), with the
    board's configuration for its resolution and period; its motor encoder, where it has one,
    identifies the drive (not when the host put a simulated board on the rigid wheel). A
    board's table is its own: ``seed`` is refused (:meth:`Board.select_plant` seeds a
    simulated one). A Ctrl-C stops it between two experiments, the board idle.

    Raises:
        ValueError: an unknown or invalid ``config`` field (named).
        RuntimeError: an experiment could not be done, or a fit failed.
        OSError: the log cannot be written.
        BoardError: on a board, the board or its link failed (what was happening named).

    >>> ident = tw.identify(tw.Plant(), seed=1, quick=True)
    >>> abs(ident.model.inertia / tw.Plant().inertia - 1) < 0.01
    True
    """
    plant = plant if plant is not None else _native.Plant()
    data = _native.identify(plant, seed, None if config is None else json.dumps(dict(config)),
                            None if mcap is None else os.fspath(mcap), quick=bool(quick))
    return _result(data)


def identify_mcap(path: PathLike) -> Identification:
    """Replays the analysis of an identification logged with ``identify(..., mcap=path)``
    (or the CLI's ``identify --mcap``): the same model from the log alone, the compliant
    drive's ``[drive]`` included when the run identified it.

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "identify.mcap"
    >>> ident = tw.identify(seed=1, quick=True, mcap=path)
    >>> identify_mcap(path).model == ident.model
    True
    """
    return _result(_native.identify_mcap(os.fspath(path)))
