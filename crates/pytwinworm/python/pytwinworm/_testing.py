"""Test hooks: the Rust computations the tests compare the bindings with.

Not part of the API: ``pytwinworm`` does not import or export this module, and no other
module of the package uses it. Each name is the Rust function of the native submodule
``_pytwinworm._testing``:

- ``reference_paper_one_input(error)``, ``reference_paper_two_input(error, velocity)``: the
  paper's rule bases as ``twinworm_fuzzy::paper`` evaluates them (``None``: no rule fires);
- ``reference_run_move(controller, target, step, window, seed, ...)``: one Table 1 move of
  ``twinworm_lab::experiment::run_move``, its trace as columns;
- ``reference_sweep(axes, ...)``: the lab's sensitivity sweep as ``(its CSV, its text)``;
- ``plant_serde_fields()``: every key path of the serde form of the default plant
  parameters, sorted.
"""

from __future__ import annotations

from ._pytwinworm import _testing as _native_testing

reference_paper_one_input = _native_testing.reference_paper_one_input
reference_paper_two_input = _native_testing.reference_paper_two_input
reference_run_move = _native_testing.reference_run_move
reference_sweep = _native_testing.reference_sweep
plant_serde_fields = _native_testing.plant_serde_fields
serve_board = _native_testing.serve_board

__all__ = ["plant_serde_fields", "reference_paper_one_input", "reference_paper_two_input",
           "reference_run_move", "reference_sweep", "serve_board"]
