"""Type stubs of the native module ``pytwinworm._pytwinworm`` (Rust, pyo3 + numpy).

Use it through the package: ``pytwinworm``, ``pytwinworm.fuzzy``. This file types the module
and nothing more: the docstrings are the Rust doc comments, the runtime ``__doc__`` that
``help()``, doctest and the rendered reference (``scripts/pydoc``) read, so none is repeated
here (``tests/test_docstring_examples.py`` checks that).
"""

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, TypedDict, Union, final

import numpy as np
import numpy.typing as npt

__version__: str
#: The statistics of a Table 1 row, in the lab's order.
TABLE_STATS: List[str]
POSITION_CLASSES: List[str]
CONTROLLERS: List[str]
PLANTS: List[str]
DESIGNS: List[str]

def choose(argument: str, value: object, allowed: Sequence[str]) -> str: ...

_ArrayLike = npt.ArrayLike
_Float = Union[float, int, np.floating, np.integer]
_Params = Union[Tuple[float, float, float], Tuple[float, float, float, float], Sequence[float]]
_Variable = Tuple[str, Tuple[float, float], Mapping[str, _Params]]
_Rule = Union[
    Tuple[Sequence[Optional[str]], str],
    Tuple[Sequence[Optional[str]], str, float],
    Tuple[str, str],
    Tuple[str, str, float],
]

# Typing only: what ``Mamdani.trace`` returns (a plain dict at run time).
class _RuleTrace(TypedDict):
    inputs: Dict[str, float]
    degrees: List[Dict[str, float]]
    strengths: List[float]
    levels: Dict[str, float]
    output: Optional[float]
    fired: bool

@final
class Mamdani:
    def __new__(
        cls,
        inputs: Sequence[_Variable],
        output: _Variable,
        rules: Sequence[_Rule],
        no_rule: Optional[float] = None,
        defuzzifier: Optional[str] = None,
        and_: Optional[str] = None,
    ) -> "Mamdani": ...
    def evaluate(self, *inputs: _Float) -> Optional[float]: ...
    def evaluate_many(self, *arrays: _ArrayLike) -> npt.NDArray[np.float64]: ...
    def trace(self, *inputs: _Float) -> _RuleTrace: ...
    def save(self, path: str) -> None: ...
    def membership(self, variable: str, term: str, x: _ArrayLike) -> npt.NDArray[np.float64]: ...
    def output_membership(
        self, levels: Union[Mapping[str, float], Sequence[float]], y: _ArrayLike
    ) -> npt.NDArray[np.float64]: ...
    def with_options(
        self, *, no_rule: Optional[float] = ..., defuzzifier: str = ..., and_: str = ...
    ) -> "Mamdani": ...
    @property
    def inputs(self) -> List[Tuple[str, Tuple[float, float], Dict[str, Tuple[float, ...]]]]: ...
    @property
    def output(self) -> Tuple[str, Tuple[float, float], Dict[str, Tuple[float, ...]]]: ...
    @property
    def rules(self) -> List[Tuple[Any, ...]]: ...
    @property
    def input_names(self) -> List[str]: ...
    @property
    def no_rule(self) -> Optional[float]: ...
    @property
    def defuzzifier(self) -> str: ...
    @property
    def and_(self) -> str: ...
    @property
    def paper(self) -> Optional[str]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...

def paper_one_input(
    no_rule: Optional[float] = None, defuzzifier: Optional[str] = None, and_: Optional[str] = None
) -> Mamdani: ...
def paper_two_input(
    no_rule: Optional[float] = None, defuzzifier: Optional[str] = None, and_: Optional[str] = None
) -> Mamdani: ...

_Profile = Union[float, Tuple[float, Sequence[Tuple[int, float, float]]]]

@final
class Plant:
    PARAMETERS: List[Tuple[str, str]]
    PATHS: Dict[str, str]
    DRIVE_PARAMETERS: List[Tuple[str, str]]
    DRIVE_PATHS: Dict[str, str]
    model: str
    compliant: bool
    rad_per_count: float
    inertia: float
    period: float
    teeth: int
    dac_bits: Optional[int]
    dac_min_v: float
    dac_max_v: float
    motor_gain: float
    gear_ratio: float
    torque_limit: float
    counts_per_rev: int
    encoder_noise: float
    static_friction_a: Tuple[float, Tuple[Tuple[int, float, float], ...]]
    dynamic_friction_a: Tuple[float, Tuple[Tuple[int, float, float], ...]]
    static_friction_b: Tuple[float, Tuple[Tuple[int, float, float], ...]]
    dynamic_friction_b: Tuple[float, Tuple[Tuple[int, float, float], ...]]
    preload_drag: float
    viscous: float
    zero_velocity_band: float
    variation: float
    lugre_stiffness: float
    lugre_damping: float
    lugre_stribeck_velocity: float
    lugre_substep: float
    stribeck_velocity: float
    # The compliant drive's parameters (``compliant=True`` only).
    rotor_inertia: float
    worm_inertia: float
    shaft_stiffness: float
    mesh_stiffness: float
    damping_ratio: float
    dead_band: float
    rotor_friction: float
    wheel_friction: float
    amplifier_offset: float
    cogging_amplitude: float
    cogging_periods: int
    motor_counts_per_rev: int

    def __new__(cls, **params: Any) -> "Plant": ...
    def replace(self, **params: Any) -> "Plant": ...
    def params(self) -> Dict[str, Any]: ...
    def static_friction(self, theta: _ArrayLike, worm: Optional[str] = "A") -> npt.NDArray[np.float64]: ...
    def dynamic_friction(self, theta: _ArrayLike, worm: Optional[str] = "A") -> npt.NDArray[np.float64]: ...
    def static_slope(self, theta: _ArrayLike, worm: Optional[str] = "A") -> npt.NDArray[np.float64]: ...
    def fault_monitor(self) -> Dict[str, Any]: ...
    def class_targets(
        self, position_class: str, k: Optional[int] = None, seed: Optional[int] = None
    ) -> List[float]: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class PD:
    PARAMETERS: List[str]
    kind: str
    kp0: Optional[float]
    period: float
    rad_per_count: float
    torque_limit: float
    velocity_filter_tau: float
    inertia: float
    def params(self) -> Dict[str, Any]: ...
    def __eq__(self, other: object, /) -> bool: ...
    omega_n: float
    zeta: float
    def __new__(cls, **params: Any) -> "PD": ...
    def replace(self, **params: Any) -> "PD": ...

@final
class Fuzzy1:
    PARAMETERS: List[str]
    kind: str
    kp0: Optional[float]
    period: float
    rad_per_count: float
    torque_limit: float
    velocity_filter_tau: float
    inertia: float
    def params(self) -> Dict[str, Any]: ...
    def __eq__(self, other: object, /) -> bool: ...
    omega_n: float
    zeta: float
    error_scale_counts: float
    gain_step: float
    still_ticks: int
    max_adjustments: int
    kp_max_ratio: float
    rules: Mamdani
    def __new__(cls, **params: Any) -> "Fuzzy1": ...
    def replace(self, **params: Any) -> "Fuzzy1": ...

@final
class Fuzzy2:
    PARAMETERS: List[str]
    kind: str
    kp0: Optional[float]
    period: float
    rad_per_count: float
    torque_limit: float
    velocity_filter_tau: float
    inertia: float
    def params(self) -> Dict[str, Any]: ...
    def __eq__(self, other: object, /) -> bool: ...
    omega_n: float
    zeta: float
    error_scale_counts: float
    velocity_scale: float
    gain_step: float
    kp_max_ratio: float
    rules: Mamdani
    def __new__(cls, **params: Any) -> "Fuzzy2": ...
    def replace(self, **params: Any) -> "Fuzzy2": ...

@final
class PDF:
    PARAMETERS: List[str]
    kind: str
    kp0: Optional[float]
    period: float
    rad_per_count: float
    torque_limit: float
    velocity_filter_tau: float
    inertia: float
    def params(self) -> Dict[str, Any]: ...
    def __eq__(self, other: object, /) -> bool: ...
    pole: float
    def __new__(cls, **params: Any) -> "PDF": ...
    def replace(self, **params: Any) -> "PDF": ...

class BoardError(OSError): ...

@final
class Board:
    def __new__(
        cls, port: str, baud: Optional[int] = None, timeout: Optional[float] = None
    ) -> "Board": ...
    def __enter__(self) -> "Board": ...
    def __exit__(self, *args: object) -> bool: ...
    def close(self) -> None: ...
    @property
    def closed(self) -> bool: ...
    @property
    def port(self) -> str: ...
    @property
    def info(self) -> Dict[str, Any]: ...
    @property
    def timeout(self) -> float: ...
    @timeout.setter
    def timeout(self, timeout: float) -> None: ...
    def status(self) -> Dict[str, Any]: ...
    @property
    def settings(self) -> Dict[str, Any]: ...
    @settings.setter
    def settings(self, settings: Mapping[str, Any]) -> None: ...
    def configure(
        self,
        model: Any,
        controller: Optional[str] = None,
        compliance_filter: Optional[str] = None,
    ) -> Dict[str, Any]: ...
    def save(self) -> None: ...
    def clear_fault(self) -> None: ...
    def reconnect(self) -> None: ...
    def move(self, target_deg: float, window: Optional[float] = None) -> Dict[str, Any]: ...
    def select_plant(self, plant: Union[str, Plant], seed: Optional[int] = None) -> None: ...
    @property
    def plant(self) -> Optional[Plant]: ...

def simulate_columns(
    plant: Union[Plant, Board],
    controller: Union[None, PD, Fuzzy1, Fuzzy2, PDF],
    target: float,
    duration: Optional[float] = None,
    seed: Optional[int] = None,
    *,
    step: Optional[float] = None,
    start: Optional[float] = None,
    mcap: Optional[str] = None,
    fault: Optional[str] = None,
    fault_at: Optional[float] = None,
) -> Dict[str, Any]: ...
@final
class TableData:
    @staticmethod
    def from_json(document: str) -> "TableData": ...
    def to_json(self) -> str: ...
    def render(self) -> str: ...
    @property
    def protocol(self) -> Dict[str, Any]: ...
    @property
    def pdf_pole(self) -> float: ...
    @property
    def rows(self) -> List[Dict[str, Any]]: ...
    @property
    def verdicts(self) -> List[Dict[str, Any]]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str]]: ...

def run_table(
    plant: Union[None, Plant, Board] = None,
    controllers: Optional[Mapping[str, Any]] = None,
    *,
    targets_per_class: Optional[int] = None,
    repeats: Optional[int] = None,
    seed: Optional[int] = None,
    step: Optional[float] = None,
    window: Optional[float] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
    design: Any = None,
    mcap: Optional[str] = None,
    compliance_filter: Optional[str] = None,
    keep: Optional[Sequence[str]] = None,
) -> TableData: ...
def render_side_by_side(tables: Sequence[TableData]) -> str: ...
def tables_from_json(document: str) -> List[Tuple[str, TableData]]: ...
def paper_table() -> List[Tuple[str, Tuple[float, float], Tuple[float, float]]]: ...

# Typing only: what ``sweep_axes`` returns per axis (a plain dict at run time).
class _SweepAxis(TypedDict):
    name: str
    title: str
    label: str
    default: float
    range: Tuple[float, float]
    is_pole: bool
    values: List[float]

def paper_sweep(
    axes: Union[None, str, Sequence[str]] = None,
    *,
    values: Optional[Mapping[str, Sequence[float]]] = None,
    targets_per_class: Optional[int] = None,
    repeats: Optional[int] = None,
    seeds: Optional[int] = None,
    seed: Optional[int] = None,
    span: Optional[float] = None,
    steps: Optional[int] = None,
) -> List[Dict[str, Any]]: ...
def sweep_axes(span: Optional[float] = None, steps: Optional[int] = None) -> List[_SweepAxis]: ...
def sweep_paper_ranges() -> Tuple[Tuple[float, float], Tuple[float, float]]: ...
def read_mcap_columns(path: str) -> Dict[str, Any]: ...
def parameter_limits() -> Dict[str, Tuple[float, float, str]]: ...
def identify(
    plant: Union[Plant, Board],
    seed: Optional[int] = None,
    config_json: Optional[str] = None,
    mcap: Optional[str] = None,
    quick: bool = False,
) -> Dict[str, Any]: ...
def identify_mcap(path: str) -> Dict[str, Any]: ...
def model_dict(toml: str) -> Dict[str, Any]: ...
def model_of_plant(plant: Plant) -> str: ...
def save_model_file(path: str, toml: str) -> None: ...
def model_to_plant(toml: str, base: Plant) -> Plant: ...
def _write_torque_probe(torque: float) -> Tuple[Optional[str], int]: ...

class FuzzySystem:
    def evaluate(self, *inputs: float) -> Tuple[Optional[float], ...]: ...
    def evaluate_many(self, *arrays: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    @property
    def input_names(self) -> List[str]: ...
    @property
    def output_names(self) -> List[str]: ...
    @property
    def input_ranges(self) -> List[Tuple[float, float]]: ...
    @property
    def output_ranges(self) -> List[Tuple[float, float]]: ...
    def to_fll(self) -> str: ...
    def save(self, path: str) -> None: ...
    def trace(self, *inputs: float) -> Dict[str, Any]: ...

def load_fuzzy(path: str) -> FuzzySystem: ...

class _testing:
    @staticmethod
    def reference_paper_one_input(error: float) -> Optional[float]: ...
    @staticmethod
    def reference_paper_two_input(error: float, velocity: float) -> Optional[float]: ...
    @staticmethod
    def reference_sweep(
        axes: Union[None, str, Sequence[str]] = None,
        *,
        values: Optional[Mapping[str, Sequence[float]]] = None,
        targets_per_class: Optional[int] = None,
        repeats: Optional[int] = None,
        seeds: Optional[int] = None,
        seed: Optional[int] = None,
        span: Optional[float] = None,
        steps: Optional[int] = None,
    ) -> Tuple[str, str]: ...
    @staticmethod
    def reference_run_move(
        controller: str,
        target: float,
        step: float,
        window: float,
        seed: int,
        pdf_pole: float = 60.0,
        friction: str = "karnopp",
        plant: Optional[Plant] = None,
    ) -> Dict[str, Any]: ...
    @staticmethod
    def plant_serde_fields() -> List[str]: ...
    @staticmethod
    def serve_board() -> int: ...
