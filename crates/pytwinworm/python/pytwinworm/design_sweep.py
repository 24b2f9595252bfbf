"""Design sweeps: Table 1 per design, on one machine or a cluster (:func:`sweep`, :func:`grid`).

A *design* is a dict of ``"controller.parameter"`` or ``"plant.parameter"`` to a value:

>>> import pytwinworm as tw
>>> tw.grid({"fuzzy2.gain_step": [0.01, 0.03], "pdf.pole": [40.0, 60.0]})[:2]
[{'fuzzy2.gain_step': 0.01, 'pdf.pole': 40.0}, {'fuzzy2.gain_step': 0.01, 'pdf.pole': 60.0}]

Controllers are ``pd``, ``fuzzy1``, ``fuzzy2`` and ``pdf`` with the keywords of
:class:`pytwinworm.PD` etc.; ``plant`` takes the keywords of :class:`pytwinworm.Plant` (on
the compliant drive also its drive's). Every design runs one :func:`pytwinworm.run_table`
with the sweep's table options; a parameter the design step would otherwise set
(``pdf.pole``, which Table 1 tunes; the inertias, fuzzy error scales and gain bounds) is held
at the design's value (``run_table(keep=...)``).

Each table is a pure function of its design and options (the moves run in parallel with
results independent of the thread count), so a sweep gives bit-identical numbers serially, on
threads, on processes or on a Dask or Ray cluster: the executor only decides where each
table runs.
"""

from __future__ import annotations

import itertools
import math
import sys
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _optional
from . import _pytwinworm as _native
from .experiment import run_table
from .vocabulary import CONTROLLERS, PLANTS, STATS, choose

#: The controller classes by the name a design key starts with.
_CLASSES = {"pd": _native.PD, "fuzzy1": _native.Fuzzy1, "fuzzy2": _native.Fuzzy2,
            "pdf": _native.PDF}
#: The table options a sweep passes on to :func:`run_table`.
TABLE_OPTIONS = ("plant", "controllers", "targets_per_class", "repeats", "seed", "step",
                 "window", "design", "compliance_filter")

Design = Mapping[str, Any]


def _check_design_count(count: int, what: str) -> None:
    """The design cap of ``twinworm sweep --design`` (``parameter_limits()["designs"]``,
    ``twinworm_lab::limits::DESIGNS``): ValueError past it, naming the count and the range."""
    low, high, _ = _native.parameter_limits()["designs"]
    if count > high:
        raise ValueError(f"`designs` = {count} is out of range (valid: {low} to {high}): {what}")


def grid(axes: Mapping[str, Sequence[Any]]) -> List[Dict[str, Any]]:
    """The cartesian product of ``{"key": [values...], ...}`` as designs, the first key
    varying slowest (``itertools.product`` order). A dict holds each key once (the
    command line refuses a repeated ``--design`` key); at most
    ``parameter_limits()["designs"]`` designs, checked before any is built (ValueError).

    >>> grid({"fuzzy2.gain_step": [0.01, 0.02], "plant.inertia": [1.5]})
    [{'fuzzy2.gain_step': 0.01, 'plant.inertia': 1.5}, {'fuzzy2.gain_step': 0.02, 'plant.inertia': 1.5}]
    """
    keys = list(axes)
    values = [list(axes[k]) for k in keys]
    _check_design_count(math.prod(len(v) for v in values),
                        "the grid of " + " x ".join(f"{len(v)} {k}" for k, v in zip(keys, values))
                        + " values")
    return [dict(zip(keys, combo)) for combo in itertools.product(*values)]


def _split(design: Design, where: str) -> Tuple[Dict[str, Any], Dict[str, Dict[str, Any]]]:
    """A design's plant keywords and per-controller keywords; ValueError names a bad key."""
    plant: Dict[str, Any] = {}
    controllers: Dict[str, Dict[str, Any]] = {}
    if not isinstance(design, Mapping):
        raise ValueError(f"{where}: expected a dict of \"controller.parameter\" or "
                         f"\"plant.parameter\" to a value, got {type(design).__name__}")
    for key, value in design.items():
        head, dot, name = str(key).partition(".")
        if not dot or not name or (head != "plant" and head not in _CLASSES):
            raise ValueError(f"{where}: key {key!r}: expected \"controller.parameter\" "
                             f"(controller {', '.join(CONTROLLERS)}) or \"plant.parameter\"")
        if head == "plant":
            plant[name] = value
        else:
            controllers.setdefault(head, {})[name] = value
    return plant, controllers


def _build(design: Design, options: Mapping[str, Any], where: str) -> Dict[str, Any]:
    """The :func:`run_table` arguments of one design (ValueError names a bad key)."""
    plant_kw, ctrl_kw = _split(design, where)
    base = options.get("plant")
    if base is None:
        base = _native.Plant()
    elif isinstance(base, str):
        base = _native.Plant(compliant=choose("plant", base, PLANTS) == "compliant")
    try:
        plant = base.replace(**plant_kw) if plant_kw else base
    except (TypeError, ValueError) as e:
        raise ValueError(f"{where}: plant: {e}") from e
    controllers = dict(options.get("controllers") or {})
    for name, kw in ctrl_kw.items():
        given = controllers.get(name, _CLASSES[name]())
        try:
            controllers[name] = given.replace(**kw)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{where}: {name}: {e}") from e
    args = {k: v for k, v in options.items() if k not in ("plant", "controllers")}
    # Every controller key is held through the design step (run_table(keep=...)); the
    # design changes only a few of them (twinworm_lab::design_sweep::HELD), the rest pass as set.
    keep = [f"{c}.{p}" for c, kw in ctrl_kw.items() for p, v in kw.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool)]
    return dict(args, plant=plant, controllers=controllers, keep=keep)


def run_design(design: Design, options: Mapping[str, Any]) -> List[Dict[str, Any]]:
    """One design's Table 1 as tidy rows (what each worker of :func:`sweep` runs): per class
    and controller, the design's values, ``class``, ``controller``, the table's
    ``pdf_pole`` (rad/s, tuned or held) and the :data:`pytwinworm.experiment.STATS`."""
    table = run_table(progress=False, **_build(design, options, "design"))
    return [dict(design, pdf_pole=table.pdf_pole, **{"class": r["class"],
                                                     "controller": r["controller"]},
                 **{k: r[k] for k in STATS}) for r in table.rows]


def _text_progress(done: int, total: int) -> None:
    width = 40
    filled = width * done // max(total, 1)
    sys.stderr.write(f"\rdesigns {done}/{total} [{'=' * filled}{' ' * (width - filled)}]")
    if done >= total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def _submitter(executor: Any) -> Callable[[Design, Mapping[str, Any]], Callable[[], Any]]:
    """``submit(design, options)`` returning a function that waits for that design's rows:
    serial, any object with ``submit`` whose futures have ``result()`` (a
    ``concurrent.futures.Executor``, a ``dask.distributed.Client``), or Ray (the ``ray``
    module, or ``"ray"``; it must be initialised)."""
    if executor is None:
        def serial(design: Design, options: Mapping[str, Any]) -> Callable[[], Any]:
            rows = run_design(design, options)
            return lambda: rows
        return serial
    if isinstance(executor, str):
        executor = choose("executor", executor, ("ray",))
    if executor == "ray" or getattr(executor, "__name__", None) == "ray":
        import ray

        remote = ray.remote(run_design)

        def on_ray(design: Design, options: Mapping[str, Any]) -> Callable[[], Any]:
            ref = remote.remote(dict(design), dict(options))
            return lambda: ray.get(ref)
        return on_ray
    submit = getattr(executor, "submit", None)
    if not callable(submit):
        raise ValueError(f"executor: expected None, a concurrent.futures.Executor, a "
                         f"dask.distributed.Client or ray, got {type(executor).__name__}")
    is_dask = type(executor).__module__.split(".")[0] == "distributed"

    def on_executor(design: Design, options: Mapping[str, Any]) -> Callable[[], Any]:
        # Dask would otherwise merge equal calls by hashing their arguments; each design
        # is one task of its own.
        extra = {"pure": False} if is_dask else {}
        future = submit(run_design, dict(design), dict(options), **extra)
        return future.result
    return on_executor


def sweep(
    designs: Iterable[Design],
    *,
    executor: Any = None,
    progress: Union[bool, Callable[[int, int], Any], None] = True,
    **table_options: Any,
) -> Any:
    """Runs Table 1 once per design and returns a tidy ``pandas.DataFrame``: one row per
    design × position class × controller, with a column per design key (NaN where a design
    leaves it at the default), ``design`` (the design's index in ``designs``), ``class``,
    ``controller``, ``pdf_pole`` (rad/s) and the statistics of :class:`pytwinworm.Table`
    (counts; ``within_one`` in [0, 1], ``mean_settling`` in s).

    Args:
        designs: dicts of ``"controller.parameter"`` / ``"plant.parameter"`` to a value
            (:func:`grid` builds a cartesian one); ``{}`` is the baseline.
        executor: where the tables run: ``None`` one after another here (each in parallel
            over the cores already); a ``concurrent.futures.ThreadPoolExecutor`` (the GIL is
            released), ``ProcessPoolExecutor``, a ``dask.distributed.Client`` (a
            ``LocalCluster`` or a real cluster), or ``ray`` (initialised).
        progress: ``True`` a text bar on stderr, ``callable(done, total)``, or ``False``.
        table_options: of :func:`pytwinworm.run_table`: ``plant`` (the base, a design's
            ``plant.*`` keys replace its parameters), ``controllers`` (the base),
            ``targets_per_class``, ``repeats``, ``seed``, ``step``, ``window``, ``design``,
            ``compliance_filter``.

    The frame's ``attrs["table_options"]`` holds the options. Needs pandas.

    Raises:
        ValueError: a bad design key or value (naming the design), or table option; more
            designs than ``parameter_limits()["designs"]``.
        TypeError: an unknown table option.

    >>> frame = tw.sweep(grid({"fuzzy2.gain_step": [0.02, 0.05]}), progress=False,
    ...                  targets_per_class=1, repeats=1, design="true")
    >>> frame.shape
    (24, 14)
    >>> sorted(set(frame["fuzzy2.gain_step"]))
    [0.02, 0.05]
    """
    pd = _optional.pandas()
    unknown = sorted(set(table_options) - set(TABLE_OPTIONS))
    if unknown:
        raise TypeError(f"sweep() got unexpected table options {unknown} "
                        f"(expected {', '.join(TABLE_OPTIONS)})")
    plant = table_options.get("plant")
    if isinstance(plant, str):
        # One plant per sweep: "both" (which run_table takes) is not among the choices.
        table_options["plant"] = choose("plant", plant, PLANTS)
    designs = [dict(d) if isinstance(d, Mapping) else d for d in designs]
    _check_design_count(len(designs), f"{len(designs)} designs")
    for i, d in enumerate(designs):
        _build(d, table_options, f"designs[{i}]")
    report = _text_progress if progress is True else (progress or None)
    submit = _submitter(executor)
    waits = [submit(d, table_options) for d in designs]
    rows: List[Dict[str, Any]] = []
    for i, wait in enumerate(waits):
        rows.extend(dict(r, design=i) for r in wait())
        if report is not None:
            report(i + 1, len(waits))
    keys = list(dict.fromkeys(k for d in designs for k in d))
    columns = keys + ["design", "class", "controller", "pdf_pole", *STATS]
    frame = pd.DataFrame(rows, columns=columns)
    frame.attrs["table_options"] = {k: repr(v) for k, v in table_options.items()}
    return frame
