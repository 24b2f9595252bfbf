"""The paper's Table 1 on the simulator: :func:`run_table` and its :class:`Table`."""

from __future__ import annotations

import math
import os
import sys
from typing import Any, Callable, Dict, List, Mapping, Optional, Union

from . import _optional
from . import _pytwinworm as _native

#: Position classes, in table order.
CLASSES = ("friction-increase", "friction-decrease", "random")
#: Controllers, in table order.
CONTROLLERS = ("pd", "fuzzy1", "fuzzy2", "pdf")
#: The statistics of each row (counts, except ``within_one`` in [0, 1] and
#: ``mean_settling`` in s).
STATS = (
    "moves",
    "mean",
    "average_deviation",
    "mean_abs",
    "max_abs",
    "within_one",
    "limit_cycles",
    "mean_settling",
    "faults",
)


class Table:
    """The simulated Table 1: statistics of the final error per position class and
    controller, with the PDF pole found by tuning and fuzzy2's verdicts against PDF.

    ``str(table)`` is the Rust rendering (the paper's numbers beside the simulated ones).
    ``rows`` is a list of dicts with ``class``, ``controller`` and the :data:`STATS`.
    A table pickles, and round-trips through :meth:`to_json` / :meth:`from_json`.
    """

    def __init__(self, document: Union[str, "_native.TableData"]) -> None:
        # The Rust table itself (its rows and protocol built as Python objects natively);
        # a JSON document is read by the Rust type.
        if isinstance(document, str):
            document = _native.TableData.from_json(document)
        self._table = document
        self.protocol: Dict[str, Any] = document.protocol
        self.pdf_pole: float = document.pdf_pole
        self.rows: List[Dict[str, Any]] = document.rows
        self.verdicts: List[Dict[str, Any]] = document.verdicts

    @classmethod
    def from_json(cls, document: str) -> "Table":
        """A table from :meth:`to_json` (or from ``twinworm reproduce --json``).

        Raises:
            ValueError: not a Table 1 document.
        """
        return cls(_native.TableData.from_json(document))

    def to_json(self) -> str:
        """The table as the JSON of the Rust ``Table`` (plus ``verdicts``)."""
        return self._table.to_json()

    def render(self) -> str:
        """The fixed-precision text of the Rust ``Table::render``."""
        return self._table.render()

    def __str__(self) -> str:
        return self.render()

    def __repr__(self) -> str:
        p = self.protocol
        plant = ", compliant drive" if "compliant" in (p.get("plant") or {}) else ""
        return (
            f"Table({p['targets_per_class']} targets x {p['repeats']} moves per class, "
            f"seed {p['seed']}{plant}, friction {p.get('friction', 'karnopp')}, "
            f"PDF pole {self.pdf_pole:g} rad/s)"
        )

    def __reduce__(self) -> Any:
        return (Table.from_json, (self.to_json(),))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Table) and self._table == other._table

    def get(self, position_class: str, controller: str) -> Dict[str, Any]:
        """The row of one class and controller."""
        for r in self.rows:
            if r["class"] == position_class and r["controller"] == controller:
                return r
        raise KeyError((position_class, controller))

    @staticmethod
    def paper() -> List[Dict[str, Any]]:
        """The paper's Table 1 (counts): fuzzy (two-variable) and PDF per class."""
        out = []
        for cls, fuzzy, pdf in _native.paper_table():
            for ctrl, (dev, avg) in (("fuzzy2", fuzzy), ("pdf", pdf)):
                out.append({"class": cls, "controller": ctrl, "average_deviation": dev,
                            "mean": avg})
        return out

    def to_pandas(self) -> Any:
        """The rows as a ``pandas.DataFrame`` indexed by (class, controller), with the
        paper's figures as ``paper_average_deviation`` / ``paper_mean`` (extra ``pandas``)."""
        pd = _optional.pandas()
        frame = pd.DataFrame(self.rows).set_index(["class", "controller"])
        paper = pd.DataFrame(self.paper()).set_index(["class", "controller"])
        frame["paper_average_deviation"] = paper["average_deviation"]
        frame["paper_mean"] = paper["mean"]
        frame.attrs["pdf_pole"] = self.pdf_pole
        frame.attrs["protocol"] = dict(self.protocol)
        return frame

    def to_markdown(self) -> str:
        """The table as a GitHub markdown table (counts), the paper's figures beside."""
        paper = {(r["class"], r["controller"]): r for r in self.paper()}
        lines = [
            "| position | controller | avg dev | average | max abs | within ±1 | limit cycles "
            "| settling (s) | paper avg dev | paper average |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for r in self.rows:
            p = paper.get((r["class"], r["controller"]))
            settle = "-" if r["mean_settling"] is None else f"{r['mean_settling']:.3f}"
            pd_, pa = ("-", "-") if p is None else (f"{p['average_deviation']:.2f}",
                                                    f"{p['mean']:.1f}")
            lines.append(
                f"| {r['class']} | {r['controller']} | {r['average_deviation']:.2f} | "
                f"{r['mean']:.2f} | {r['max_abs']} | {100 * r['within_one']:.0f} % | "
                f"{r['limit_cycles']} | {settle} | {pd_} | {pa} |"
            )
        return "\n".join(lines) + "\n"


def _text_progress(done: int, total: int) -> None:
    width = 40
    filled = width * done // max(total, 1)
    sys.stderr.write(f"\rmoves {done}/{total} [{'=' * filled}{' ' * (width - filled)}]")
    if done >= total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def run_table(
    plant: Optional["_native.Plant"] = None,
    controllers: Optional[Mapping[str, Any]] = None,
    *,
    targets_per_class: int = 10,
    repeats: int = 10,
    seed: int = 1,
    step: float = math.pi / 180.0,
    window: float = 1.5,
    progress: Union[None, bool, Callable[[int, int], Any]] = None,
    design: Any = None,
    mcap: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Table:
    """Runs the paper's Table 1 protocol on the simulator (in parallel, GIL released).

    Args:
        plant: a :class:`pytwinworm.Plant` (model karnopp, stribeck or lugre); default
            ``Plant()``. With ``Plant(compliant=True, ...)`` every move (and the PDF tuning)
            runs on the compliant drive, as ``twinworm reproduce --plant compliant``; the
            table's ``protocol["plant"]`` is then ``{"compliant": {drive parameters}}``
            (absent for the rigid wheel).
        controllers: ``{"pd": PD(...), "fuzzy1": ..., "fuzzy2": ..., "pdf": ...}``, any
            subset (the others default); fuzzy ones with the paper's rules. PDF's pole is
            tuned at one friction-increase position, as in the paper.
        targets_per_class, repeats, seed, step, window: the protocol (K, M, seed, index step
            in rad, move window in s).
        progress: ``True`` for a text bar on stderr, or ``callable(done, total)`` called
            about every 0.1 s from the calling thread.
        design: what the experimenter designs from, as the paper did from identification: a
            :class:`pytwinworm.identify.Model` (or a ``Plant``). The position classes, the
            controllers' design (inertia, hence Kp0 and Kd, and the fuzzy error scale from
            its friction) and the PDF tuning position come from it; the moves run on
            ``plant``. Default: the plant itself, with the controllers as given. With a
            design the fuzzy gain bound ``Kp_max`` is also made safe on the sampled loop of
            the plant's chain with the design's inertia (``Controllers::bounded_for``, as
            ``run_table_with_design`` and ``twinworm reproduce``): on the compliant drive a
            small fraction of the configured bound; on the rigid wheel above the gains its
            moves reach.
        mcap: also log every move (all ticks) to this MCAP file.

    Raises:
        ValueError: naming the argument.
    """
    if progress is True:
        progress = _text_progress
    elif progress is False:
        progress = None
    if design is not None and not isinstance(design, _native.Plant):
        to_plant = getattr(design, "to_plant", None)
        if to_plant is None:
            raise ValueError(f"design: expected a Model or a Plant, got {type(design).__name__}")
        design = to_plant(plant if plant is not None else _native.Plant())
    table = _native.run_table(
        plant,
        dict(controllers) if isinstance(controllers, Mapping) else controllers,
        targets_per_class=targets_per_class,
        repeats=repeats,
        seed=seed,
        step=step,
        window=window,
        progress=progress,
        design=design,
        mcap=None if mcap is None else os.fspath(mcap),
    )
    return Table(table)
