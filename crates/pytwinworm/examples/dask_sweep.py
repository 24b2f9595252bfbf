"""A design sweep on a Dask cluster: Table 1 of the simulated table for a handful of values
of the fuzzy adjustable PD's gain step, each design one task on a
``dask.distributed.LocalCluster`` of 2 workers (processes), gathered into one tidy pandas
DataFrame (design x position class x controller).

``fuzzy2.gain_step`` is the change of Kp per tick at full rule output, in units of Kp0; the
statistics are final position errors in encoder counts (1 count = 6.48").

    python crates/pytwinworm/examples/dask_sweep.py
"""

from dask.distributed import Client, LocalCluster

import pytwinworm as tw


def main() -> None:
    designs = tw.grid({"fuzzy2.gain_step": [0.01, 0.03, 0.05, 0.1]})
    # Small tables so the sweep takes seconds: 1 target per class, 2 moves each.
    options = dict(targets_per_class=1, repeats=2, seed=1)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        print(f"cluster: {len(client.scheduler_info()['workers'])} workers")
        frame = tw.sweep(designs, executor=client, progress=False, **options)
    fuzzy2 = frame[frame["controller"] == "fuzzy2"]
    summary = fuzzy2.pivot_table(index="fuzzy2.gain_step", columns="class",
                                 values="mean_abs")
    print("fuzzy2 mean |final error| (counts) by gain step and position class:")
    print(summary.round(2).to_string())

    # What the example shows: every design ran, on the cluster, and gave a full table;
    # the same sweep run here, serially, gives the same numbers (each table is a pure
    # function of its design).
    assert len(frame) == len(designs) * 3 * 4, len(frame)
    serial = tw.sweep(designs[:1], progress=False, **options)
    first = frame[frame["design"] == 0].reset_index(drop=True)
    assert first["mean"].tolist() == serial["mean"].tolist()
    print(f"dask sweep: {len(designs)} designs, {len(frame)} rows, cluster = serial")


if __name__ == "__main__":
    # Worker processes import this file again; the guard keeps them from starting a cluster.
    main()
