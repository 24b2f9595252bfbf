"""The paper's Table 1 on the simulator: :func:`run_table` and its :class:`Table`."""

from __future__ import annotations

import math
import os
import sys
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

from . import _figures, _optional
from . import _pytwinworm as _native
from .vocabulary import CLASSES, CONTROLLERS, PLANTS, STATS, choose

__all__ = ["CLASSES", "CONTROLLERS", "PLANTS", "STATS", "Table", "Tables", "run_table"]

#: What ``run_table(design=...)`` takes by name: the identified model, or the true one.
DESIGNS = tuple(_native.DESIGNS)
#: The torque filters of ``run_table(compliance_filter=...)`` (``reproduce
#: --compliance-filter``).
COMPLIANCE_FILTERS = ("none", "notch", "lag")


class Table:
    """The simulated Table 1: statistics of the final error per position class and
    controller, with the PDF pole found by tuning and fuzzy2's verdicts against PDF.

    ``str(table)`` is the Rust rendering (the paper's numbers beside the simulated ones).
    ``rows`` is a list of dicts with ``class``, ``controller`` and the :data:`STATS`.
    A table pickles, and round-trips through :meth:`to_json` / :meth:`from_json`.

    >>> table = tw.run_table(targets_per_class=1, repeats=1, seed=1, design=None)
    >>> table
    Table(1 targets x 1 moves per class, seed 1, friction karnopp, PDF pole 60 rad/s)
    >>> table.get("random", "fuzzy2")["moves"]
    1
    >>> Table.from_json(table.to_json()) == table
    True
    >>> print(table.render().splitlines()[0][:36])
    Table 1, simulated: final position e
    >>> table.to_pandas().shape
    (12, 11)
    >>> table.paper()[0]
    {'class': 'friction-increase', 'controller': 'fuzzy2', 'average_deviation': 1.88, 'mean': 2.4}
    >>> table.to_markdown().splitlines()[0]
    '| position | controller | avg dev | average | max abs | within ±1 | limit cycles | settling (s) | paper avg dev | paper average |'
    >>> len(table.plot())
    2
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
    def from_json(cls, document: str) -> Union["Table", "Tables"]:
        """A table from :meth:`to_json` or ``twinworm reproduce --json``: a :class:`Table`
        for one plant, or :class:`Tables` for the two-plant document of ``reproduce``'s
        default ``--plant both`` (``{"rigid": ..., "compliant": ...}``).

        Raises:
            ValueError: not a Table 1 document.
        """
        if _is_plants_document(document):
            return Tables.from_json(document)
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
        """The row of one class and controller (names as :func:`pytwinworm.vocabulary.choose`
        reads them).

        Raises:
            ValueError: an unknown class or controller.
            KeyError: a controller the table did not run.
        """
        position_class = choose("position_class", position_class, CLASSES)
        controller = choose("controller", controller, CONTROLLERS)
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

    def _repr_markdown_(self) -> str:
        return self.to_markdown()

    def _repr_html_(self) -> str:
        return _html_table(self)

    def plot(self, ax: Any = None) -> Any:
        """Bars of ``|average|`` and average deviation (counts) per class and controller,
        the paper's hatched (:func:`pytwinworm.plot.table_bars`), on two matplotlib axes:
        ``ax`` (a pair) if given, else a new figure's. Returns the two axes."""
        fig = _figures.draw("table_bars", self, ax=ax)
        return list(ax) if ax is not None else fig.axes[:2]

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


def _is_plants_document(document: str) -> bool:
    """Whether a JSON document is ``reproduce``'s two-plant one (top-level plant keys)."""
    import json

    try:
        doc = json.loads(document)
    except ValueError:
        return False
    return isinstance(doc, dict) and bool(doc) and set(doc) <= set(PLANTS)


def _html_table(table: Table) -> str:
    """The rows as an HTML table (counts; settling in s), the paper's figures beside."""
    import html

    paper = {(r["class"], r["controller"]): r for r in Table.paper()}
    head = ("position", "controller", "avg dev", "average", "max abs", "within ±1",
            "limit cycles", "settling (s)", "paper avg dev", "paper average")
    out = [f"<table><caption>{html.escape(repr(table))}</caption><thead><tr>"]
    out += [f"<th>{html.escape(h)}</th>" for h in head]
    out.append("</tr></thead><tbody>")
    for r in table.rows:
        p = paper.get((r["class"], r["controller"]))
        settle = "-" if r["mean_settling"] is None else f"{r['mean_settling']:.3f}"
        cells = (r["class"], r["controller"], f"{r['average_deviation']:.2f}",
                 f"{r['mean']:.2f}", str(r["max_abs"]), f"{100 * r['within_one']:.0f} %",
                 str(r["limit_cycles"]), settle,
                 "-" if p is None else f"{p['average_deviation']:.2f}",
                 "-" if p is None else f"{p['mean']:.1f}")
        out.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


class Tables(Mapping[str, Table]):
    """Table 1 on several plants (``"rigid"``, ``"compliant"``), as ``twinworm reproduce``
    runs them by default: a read-only mapping from plant name to :class:`Table`.

    ``str(tables)`` is exactly what ``reproduce`` prints on stdout: each table, then all of
    them side by side with the paper's figures. :meth:`to_json` is the document of
    ``reproduce --json`` (``{"rigid": ..., "compliant": ...}``, each table with its
    ``verdicts``).

    >>> tables = tw.run_table("both", targets_per_class=1, repeats=1, seed=1, design=None)
    >>> list(tables)
    ['rigid', 'compliant']
    >>> list(Tables.from_json(tables.to_json())) == list(tables)
    True
    >>> print(tables.render().splitlines()[0][:36])
    Table 1, simulated: final position e
    >>> tables.to_pandas().shape
    (24, 11)
    """

    def __init__(self, tables: Mapping[str, Table]) -> None:
        self._tables: Dict[str, Table] = {k: tables[k] for k in PLANTS if k in tables}
        if len(self._tables) != len(tables) or not self._tables:
            raise ValueError(f"tables: expected plants among {PLANTS}, got {list(tables)}")

    @classmethod
    def from_json(cls, document: str) -> "Tables":
        """The tables of ``twinworm reproduce --json`` with both plants (or :meth:`to_json`).

        Raises:
            ValueError: not such a document.
        """
        return cls({name: Table(data) for name, data in _native.tables_from_json(document)})

    def to_json(self) -> str:
        """``{"rigid": table, "compliant": table}`` with each table's :meth:`Table.to_json`."""
        parts = (f'"{name}":{t.to_json()}' for name, t in self._tables.items())
        return "{" + ",".join(parts) + "}"

    def render(self) -> str:
        """What ``twinworm reproduce`` prints: each table, then them side by side."""
        blocks = [t.render() for t in self._tables.values()]
        if len(blocks) > 1:
            blocks.append(_native.render_side_by_side([t._table for t in self._tables.values()]))
        return "\n".join(blocks)

    def __str__(self) -> str:
        return self.render()

    def __getitem__(self, name: str) -> Table:
        return self._tables[name]

    def __iter__(self) -> Any:
        return iter(self._tables)

    def __len__(self) -> int:
        return len(self._tables)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Tables) and self._tables == other._tables

    def __repr__(self) -> str:
        return "Tables(" + ", ".join(f"{k}={t!r}" for k, t in self._tables.items()) + ")"

    def __reduce__(self) -> Any:
        return (Tables.from_json, (self.to_json(),))

    def to_pandas(self) -> Any:
        """All rows as one ``pandas.DataFrame`` indexed by (plant, class, controller)."""
        pd = _optional.pandas()
        return pd.concat({k: t.to_pandas() for k, t in self._tables.items()}, names=["plant"])

    def _repr_markdown_(self) -> str:
        return "\n".join(f"**{k}**\n\n{t.to_markdown()}" for k, t in self._tables.items())

    def _repr_html_(self) -> str:
        return "".join(f"<h4>{k}</h4>{_html_table(t)}" for k, t in self._tables.items())


def _text_progress(done: int, total: int) -> None:
    width = 40
    filled = width * done // max(total, 1)
    sys.stderr.write(f"\rmoves {done}/{total} [{'=' * filled}{' ' * (width - filled)}]")
    if done >= total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def run_table(
    plant: Union[None, str, "_native.Plant", "_native.Board"] = None,
    controllers: Optional[Mapping[str, Any]] = None,
    *,
    targets_per_class: int = 10,
    repeats: int = 10,
    seed: int = 1,
    step: float = math.pi / 180.0,
    window: float = 1.5,
    progress: Union[None, bool, Callable[[int, int], Any]] = None,
    design: Any = "identified",
    compliance_filter: Optional[str] = None,
    keep: Sequence[str] = (),
    mcap: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Union[Table, Tables]:
    """Runs the paper's Table 1 protocol on the simulator (in parallel, GIL released).

    The defaults are those of ``twinworm reproduce`` (one definition in the lab crate,
    ``twinworm_lab::defaults``): the same arguments print the same table from both —
    ``run_table(targets_per_class=K, repeats=M, seed=S)`` is ``reproduce --plant rigid
    --targets K --repeats M --seed S``, and ``run_table("both", ...)`` is ``reproduce``'s
    default ``--plant both``.

    Args:
        plant: a :class:`pytwinworm.Plant` (model karnopp, stribeck or lugre); or
            ``"rigid"`` (``Plant()``, the default), ``"compliant"`` (``Plant(compliant=True)``)
            or ``"both"`` (the two, a :class:`Tables`). With ``Plant(compliant=True, ...)``
            every move (and the PDF tuning) runs on the compliant drive, as ``twinworm
            reproduce --plant compliant``; the table's ``protocol["plant"]`` is then
            ``{"compliant": {drive parameters}}`` (absent for the rigid wheel).
        controllers: ``{"pd": PD(...), "fuzzy1": ..., "fuzzy2": ..., "pdf": ...}``, any
            subset (the others default); fuzzy ones with the paper's rules. PDF's pole is
            tuned at one friction-increase position, as in the paper.
        targets_per_class, repeats, seed, step, window: the protocol (K, M, seed, index step
            in rad, move window in s).
        progress: ``True`` for a text bar on stderr, or ``callable(done, total)`` called
            about every 0.1 s from the calling thread.
        design: what the experimenter designs from, as the paper did from identification:

            - ``"identified"`` (the default, as ``reproduce``): the **identified model**, a
              model identified on the simulated plant first (with ``seed``; on the
              compliant drive its drive modes too);
            - ``"true"``: the **true model**, the simulator's own parameters
              (``reproduce --true-model``);
            - a :class:`pytwinworm.identify.Model` (``reproduce --model FILE``) or a
              ``Plant``: that model;
            - ``None``: no design, the controllers run exactly as given.

            With a design, the position classes, the controllers' design (inertia, hence
            Kp0 and Kd, and the fuzzy error scale from its friction) and the PDF tuning
            position come from it; the moves run on ``plant``; the fuzzy gain bound
            ``Kp_max`` is made safe on the sampled loop of the plant's chain with the
            design's inertia (``Controllers::bounded_for``): on the compliant drive a small
            fraction of the configured bound; on the rigid wheel above the gains its moves
            reach.
        compliance_filter: ``"none"`` (the default on a ``Plant``), ``"notch"`` or
            ``"lag"``: a torque filter of the PD family against the drive's compliance
            (``reproduce --compliance-filter``); needs a design. On a ``Board`` the default
            is the laboratory's choice (the lag where the identified drive limits the gain).
        keep: ``"controller.parameter"`` names whose configured values the design must not
            change (a design sweep sets them): ``"pdf.pole"`` (then fixed, not tuned), the
            inertias (``"pd.inertia"``, ...), ``"fuzzy2.error_scale_counts"``,
            ``"fuzzy2.kp_max_ratio"`` and their ``fuzzy1`` twins. The design changes no other
            parameter.
        mcap: also log every move (all ticks) to this MCAP file (one plant only).

    On a :class:`pytwinworm.Board` every move runs on the board (``twinworm board
    reproduce``): the laboratory's board design for ``design`` (``"identified"``: the model of
    the last :meth:`Board.configure`; a :class:`pytwinworm.identify.Model`, a ``Plant``, or
    ``"true"`` for the table of :meth:`Board.select_plant`), uploaded in the board's ``f32``,
    each move checked bit for bit against the same move in this process when the host knows
    the simulated table. ``keep`` is refused there. A Ctrl-C stops it between two moves.

    Returns:
        a :class:`Table`, or :class:`Tables` for ``plant="both"``.

    Raises:
        ValueError: naming the argument.
        BoardError: on a board, the board or its link failed, or a move differed from the
            same move in this process.

    >>> table = tw.run_table(targets_per_class=1, repeats=1, seed=1, design=None)
    >>> row = table.get("friction-increase", "pdf")
    >>> row["moves"], row["faults"]
    (1, 0)
    """
    on_board = isinstance(plant, _native.Board)
    if isinstance(plant, str):
        plant = choose("plant", plant, PLANTS + ("both",))
        if plant == "both":
            if mcap is not None:
                raise ValueError("mcap: one plant at a time (plant=\"rigid\" or \"compliant\")")
            return Tables({name: run_table(
                name, controllers, targets_per_class=targets_per_class, repeats=repeats,
                seed=seed, step=step, window=window, progress=progress, design=design,
                compliance_filter=compliance_filter, keep=keep) for name in PLANTS})
        plant = _native.Plant(compliant=plant == "compliant")
    if progress is True:
        progress = _text_progress
    elif progress is False:
        progress = None
    if isinstance(design, str):
        design = choose("design", design, DESIGNS)
    elif design is not None and not isinstance(design, _native.Plant) and not on_board:
        to_plant = getattr(design, "to_plant", None)
        if to_plant is None:
            raise ValueError(f"design: expected \"identified\", \"true\", a Model or a Plant, "
                             f"got {type(design).__name__}")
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
        # None: "none" on a plant, the laboratory's choice on a board.
        compliance_filter=None if compliance_filter is None
        else choose("compliance_filter", compliance_filter, COMPLIANCE_FILTERS),
        keep=list(keep),
    )
    return Table(table)
