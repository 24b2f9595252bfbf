"""An MCAP log into pandas: one simulated move written with ``simulate(..., mcap=path)``
into a temporary directory, read back with ``tw.read_mcap``, and summarised as DataFrames.

Columns are per control period (1 ms): ``time`` (s), ``counts`` and ``error_counts``
(encoder counts), ``torque`` (N*m at the wheel), ``kp`` (N*m/rad), ...

    python crates/pytwinworm/examples/pandas_log.py
"""

import pathlib
import tempfile

import pytwinworm as tw

with tempfile.TemporaryDirectory() as tmp:
    path = pathlib.Path(tmp) / "move.mcap"
    trace = tw.simulate(tw.Plant(), tw.Fuzzy2(), target=1.0, duration=0.5, seed=1, mcap=path)
    log = tw.read_mcap(path)
    print(log)
    samples = log.to_pandas()
    moves = log.moves_to_pandas()

print(f"{len(samples)} samples, {len(moves)} move(s); columns: {', '.join(samples.columns[:8])}, ...")
# One line per 100 ms of the move: how the error closes and the gain grows.
every = samples[samples["tick"] % 100 == 0][["time", "error_counts", "torque", "kp"]]
print(every.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
print(samples[["error_counts", "torque", "kp"]].describe().loc[["min", "max"]].to_string())

# What the example shows: the log holds every period of the move, and its last reading
# is the move's final error.
assert len(samples) == len(trace.time), (len(samples), len(trace.time))
assert int(samples["error_counts"].iloc[-1]) == trace.final_error
print(f"pandas log: {len(samples)} rows, final error {trace.final_error} counts")
