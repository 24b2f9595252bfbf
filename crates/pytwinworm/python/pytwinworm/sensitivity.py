"""What explains the paper's numbers: the sensitivity of Table 1 to the plant, the lab's
sweep of Table 1 over the plant's physics (:func:`sweep_paper`).

The paper's PDF misses by −13.3 / −17.0 counts at the positions it was not tuned for, while
the simulator's PDF, tuned the same way, lands within a count or two. The sweep
(``twinworm_lab::sensitivity``, the same as ``twinworm sweep``) runs a reduced Table 1 of fuzzy2
and PDF with one parameter varied at a time, controllers designed from each point's true
parameters:

- ``pole-rigid``, ``pole-compliant``: PDF's triple pole, 20–120 rad/s, fixed (not tuned), on
  the rigid wheel and on the compliant drive;
- ``mesh-stiffness``: the worm–wheel mesh stiffness ``k₂`` of the compliant drive, N·m/rad;
- ``dead-band``: the clutch-handover dead band ``2b`` of the compliant drive, counts;
- ``dynamic-ratio``: ``T_d/T_s`` of both worms, on the compliant drive.

On the last three PDF's pole is tuned as in the paper; their values span ``±span`` about the
default in ``steps`` values, clipped to the axis's sane range (:func:`axes`).

The design sweeps, Table 1 per controller or plant design, are another thing:
:func:`pytwinworm.sweep` (:mod:`pytwinworm.design_sweep`).
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _optional
from . import _pytwinworm as _native
from .vocabulary import AXES, choose

__all__ = ["AXES", "CLASS_KEYS", "FIGURES", "axes", "paper_untuned", "rows_of", "sweep_paper"]

#: The class keys of the row columns: friction increase (where PDF was tuned), decrease,
#: random.
CLASS_KEYS = ("inc", "dec", "rnd")
#: The figures of each ``{controller}_{class}_`` column group.
FIGURES = ("mean", "mean_min", "mean_max", "avg_dev", "avg_dev_min", "avg_dev_max",
           "within_one", "limit_cycles", "mean_distance", "avg_dev_distance")


def axes(span: float = 0.3, steps: int = 5) -> List[Dict[str, Any]]:
    """The swept axes in table order: ``name``, ``title``, ``label`` (for plot panels),
    ``default``, ``range`` (inclusive, the lab's ``Axis::range``), ``is_pole`` and the
    ``values`` a sweep of ``span`` and ``steps`` runs (the lab's ``Axis::values``)."""
    return _native.sweep_axes(span=span, steps=steps)


def paper_untuned() -> Dict[str, Tuple[float, float]]:
    """The paper's PDF at the untuned classes, ``{"dec": (average, avg dev), "rnd": ...}``,
    counts: (−13.3, 9.22) and (−17.0, 21.2)."""
    out = {}
    for cls, _fuzzy, (dev, avg) in _native.paper_table():
        key = {"friction-decrease": "dec", "random": "rnd"}.get(cls)
        if key:
            out[key] = (avg, dev)
    return out


def sweep_paper(
    axes: Union[None, str, Sequence[str]] = None,
    *,
    values: Optional[Mapping[str, Sequence[float]]] = None,
    targets_per_class: int = 4,
    repeats: int = 4,
    seeds: int = 3,
    seed: int = 1,
    span: float = 0.3,
    steps: int = 5,
    frame: Optional[bool] = None,
) -> Any:
    """Runs the lab's sweep of Table 1 (in parallel, GIL released); one row per
    ``(axis, value)``, averaged over the seeds, in the order of ``twinworm sweep``.

    Args:
        axes: an axis name or a list of them (:data:`AXES`); default all.
        values: ``{axis: [value, ...]}`` to run instead of an axis's default values, each
            in the axis's sane range (the lab's ``Axis::check``).
        targets_per_class, repeats: the reduced Table 1 of each point (the paper: 10 x 10).
        seeds, seed: seeds ``seed .. seed + seeds`` per value.
        span, steps: the non-pole axes run ``steps`` values over ``default·(1 ± span)``
            (``0 < span ≤ 0.9``, ``1 ≤ steps ≤ 41``); the pole axes always 20, 30, …, 120.
        frame: ``True`` a ``pandas.DataFrame``, ``False`` the list of dicts; default
            (``None``) a DataFrame when pandas is installed, else the list.

    Each row: ``axis``, ``value``, ``seeds``, ``pdf_pole`` (the swept value, or the tuned
    one; ``pdf_pole_min``/``_max`` over the seeds); for ``fuzzy2`` and ``pdf`` in each class
    (:data:`CLASS_KEYS`) the :data:`FIGURES` as ``pdf_dec_mean`` etc.: the seed-mean
    average and average deviation (counts) with their seed ranges, the share within ±1, the
    limit cycles per table, and the distances from the paper (simulated − paper); then
    ``pdf_in_range_mean`` / ``pdf_in_range_avg_dev`` (untuned classes, 0–2, where PDF lands
    in the paper's ranges −17…−9 / 9…21.2), ``tables``, ``pdf_best_where_tuned`` (of
    ``2·tables`` comparisons), ``fuzzy_better_elsewhere`` (of ``4·tables``) and
    ``rms_distance`` (counts, the 12 distances). The default sweep takes ~7 s on 2 cores.

    Raises:
        ValueError: naming the argument.

    >>> rows = tw.sweep_paper("dead-band", targets_per_class=1, repeats=1, seeds=1, steps=2)
    >>> rows.shape, list(rows.columns[:2])
    ((2, 72), ['axis', 'value'])
    """
    if isinstance(axes, str):
        # One name is a list of one, as the native sweep reads it.
        axes = choose("axes[0]", axes, AXES)
    elif isinstance(axes, Sequence):
        axes = [choose(f"axes[{i}]", a, AXES) for i, a in enumerate(axes)]
    given = values
    if isinstance(values, Mapping):
        given = {}
        for key, v in values.items():
            axis = choose("values key", key, AXES)
            if axis in given:
                raise ValueError(f"values: the axis {axis!r} given twice")
            given[axis] = v
    rows = _native.paper_sweep(axes, values=given,
                               targets_per_class=targets_per_class, repeats=repeats,
                               seeds=seeds, seed=seed, span=span, steps=steps)
    if frame is None:
        try:
            import pandas  # noqa: F401
        except ImportError:
            frame = False
        else:
            frame = True
    if not frame:
        return rows
    pd = _optional.pandas()
    out = pd.DataFrame(rows)
    out.attrs["config"] = {"targets_per_class": targets_per_class, "repeats": repeats,
                           "seeds": seeds, "seed": seed, "span": span, "steps": steps}
    return out


def rows_of(sweep: Any) -> List[Dict[str, Any]]:
    """The rows of a :func:`sweep_paper` result, a DataFrame or the list, as dicts."""
    to_dict = getattr(sweep, "to_dict", None)
    if to_dict is not None:
        return list(to_dict("records"))
    return [dict(r) for r in sweep]
