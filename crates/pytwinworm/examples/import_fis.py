"""A MATLAB ``.fis`` file from Python: ``tw.fuzzy.load`` reads it (the same reader as the
Rust crate ``twinworm-fuzzy-io``), ``evaluate`` runs one point and ``evaluate_many`` a
numpy grid, NaN where no rule fires.

The file is the paper's two-input system beside the Rust example
(``crates/fuzzy-io/examples/data/paper_two_input.fis``): normalised error in [0, 1] and
approach velocity in [-1, 1] give the normalised gain change dkp in [0, 1].

    python crates/pytwinworm/examples/import_fis.py
"""

import pathlib

import numpy as np

import pytwinworm as tw

here = pathlib.Path(__file__).resolve().parent
path = here.parent.parent / "fuzzy-io" / "examples" / "data" / "paper_two_input.fis"
system = tw.fuzzy.load(path)
(dkp,) = system.evaluate(0.3, 0.6)
print(f"loaded {path.name}: dkp(0.3, 0.6) = {dkp:.15f}")

error = np.linspace(0.0, 1.0, 11)
velocity = np.full_like(error, 0.6)
many = system.evaluate_many(error, velocity)[:, 0]
print("error:", np.array2string(error, precision=2))
print("dkp:  ", np.array2string(many, precision=3))

# What the example shows: the file's system is the paper's (the built-in rules agree on the
# whole grid, NaN where neither fires), and one point agrees with the array path.
paper = tw.fuzzy.paper_two_input().evaluate_many(error, velocity)
assert np.allclose(many, paper, rtol=0, atol=1e-12, equal_nan=True), (many, paper)
assert abs(dkp - 631 / 1290) < 1e-12
assert abs(many[3] - dkp) < 1e-12
print("import fis: the file agrees with the built-in paper system")
