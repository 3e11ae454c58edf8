# Type stubs of the mdle package (docstrings live in __init__.py).
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike[str]]
__version__: str

class InputError(ValueError):
    message: str
    file: str
    line: int
    column: int
    field: str

class InternalError(RuntimeError): ...

class Program:
    @classmethod
    def from_json(cls, doc: Union[str, Mapping[str, Any]], file: str = ...) -> Program: ...
    def to_text(self) -> str: ...
    def to_json(self) -> Dict[str, Any]: ...
    @property
    def model(self) -> str: ...
    @property
    def state_names(self) -> List[str]: ...
    @property
    def control_names(self) -> List[str]: ...
    @property
    def start(self) -> List[float]: ...
    @property
    def lambda_(self) -> float: ...
    @property
    def atoms(self) -> int: ...
    def execute(self, start: Optional[Sequence[float]] = ..., world: Optional[Case] = ...,
                retrace: bool = ..., sample_dt: float = ...) -> Execution: ...

class Execution:
    final: Dict[str, float]
    length: int
    skipped: int
    duration: float
    performance: float
    time_limit_hit: bool
    executed: List[Dict[str, Any]]
    trajectory: npt.NDArray[np.float64]
    columns: List[str]
    miss: Optional[float]
    retrace: Optional[Execution]

def load_program(path_or_text: Union[PathLike, str]) -> Program: ...

class Case:
    file: str
    @classmethod
    def from_json(cls, doc: Union[str, Mapping[str, Any]], file: str = ...) -> Case: ...
    def to_json(self) -> Dict[str, Any]: ...
    def save(self, path: PathLike) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def model(self) -> str: ...
    @property
    def start(self) -> List[float]: ...
    @property
    def goal(self) -> List[float]: ...
    @property
    def bounds(self) -> List[float]: ...

def load_case(path: PathLike) -> Case: ...
def generate_case(seed: int = ..., width: float = ..., height: float = ..., obstacles: int = ...,
                  circle_fraction: float = ..., min_radius: float = ..., max_radius: float = ...,
                  min_gap: float = ..., model: str = ...) -> Case: ...

class Run:
    figures: Dict[str, Any]
    trajectory: npt.NDArray[np.float64]
    executed: Optional[Program]
    certificate_disks: Optional[Disks]
    reached: bool
    status: str
    path_length: float
    duration: float
    plan_length: int
    performance: float
    partial_plans: int
    disks: int
    min_clearance: float
    collisions: int
    unsafe_disks: int
    wall_ms: float
    ratio: float
    def __getattr__(self, name: str) -> Any: ...

def plan(case: Union[Case, PathLike], runs: int = ..., optimiser: Optional[str] = ..., **options: Any) -> List[Run]: ...

class Disks:
    def __init__(self, centres: npt.ArrayLike, radii: npt.ArrayLike = ...,
                 links: Optional[Iterable[Sequence[int]]] = ...) -> None: ...
    @classmethod
    def load(cls, path: PathLike) -> Disks: ...
    @classmethod
    def from_json(cls, doc: Union[str, Mapping[str, Any]], file: str = ...) -> Disks: ...
    def to_json(self) -> Dict[str, Any]: ...
    def save(self, path: PathLike) -> None: ...
    @property
    def centres(self) -> npt.NDArray[np.float64]: ...
    @property
    def radii(self) -> npt.NDArray[np.float64]: ...
    @property
    def links(self) -> List[tuple]: ...
    def __len__(self) -> int: ...

def sense(world: Union[Case, PathLike], pose: Sequence[float], reversing: bool = ...) -> Dict[str, Any]: ...

class OptimiseResult:
    fields: Dict[str, Any]
    program: Optional[Program]
    status: str
    backend: str
    word: List[str]
    alpha: List[float]
    beta: List[float]
    performance: Optional[float]
    duration: Optional[float]
    length: int
    final: Dict[str, float]
    kkt_residual: Optional[float]
    certificate: str
    message: str
    @property
    def ok(self) -> bool: ...
    def __getattr__(self, name: str) -> Any: ...

def optimise(program: Program, target: Sequence[float], disks: Optional[Disks] = ..., backend: str = ...,
             tolerance: float = ..., search_words: int = ..., starts: int = ...,
             time_limit: float = ...) -> OptimiseResult: ...

class Certificate:
    report: Dict[str, Any]
    @property
    def verdict(self) -> str: ...
    @property
    def ok(self) -> bool: ...
    @property
    def min_margin(self) -> Optional[float]: ...
    @property
    def witness(self) -> Optional[Dict[str, Any]]: ...
    @property
    def unknown(self) -> Optional[Dict[str, Any]]: ...
    def to_json(self) -> Dict[str, Any]: ...
    def save(self, path: PathLike) -> None: ...

def verify(program: Program, disks: Disks, initial_box: Optional[Sequence[float]] = ..., timing: str = ...,
           disturbance: Optional[Mapping[str, float]] = ..., sensor_error: Optional[float] = ...,
           budget_ms: int = ..., world: Optional[Case] = ...) -> Certificate: ...

class Recheck:
    valid: bool
    claimed: str
    pieces_checked: int
    failures: List[str]
    def __bool__(self) -> bool: ...

def recheck(path_or_dict: Union[PathLike, Mapping[str, Any], Certificate]) -> Recheck: ...
