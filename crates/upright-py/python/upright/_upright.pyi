"""Type stubs of the native module ``upright._upright`` (crates/upright-py/src/lib.rs).

The public API is ``upright`` (``__init__.py``, typed inline); this module returns
plain dicts of NumPy columns that it turns into pandas objects."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

class ScenarioError(ValueError):
    """A scenario, or a value given for one of its keys, that cannot be used."""

    #: The dotted scenario key, e.g. ``"passenger.mass_kg"`` (None: not one key).
    key: Optional[str]
    #: The value given for the key (None: unknown).
    value: Any
    #: What to do.
    fix: Optional[str]
    #: The file, when the problem is in one.
    file: Optional[str]
    #: Its 1-based line, where known.
    line: Optional[int]
    #: What is wrong, without the place and the fix.
    message: str

class Base:
    """A loaded, validated scenario."""

    @property
    def name(self) -> str: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def scenario(self) -> Dict[str, Any]: ...
    @property
    def passenger_label(self) -> str: ...
    @property
    def profile_label(self) -> str: ...

def load(
    *,
    text: Optional[str] = None,
    path: Optional[Union[str, PathLike[str]]] = None,
    table: Optional[Dict[str, Any]] = None,
    overrides: Sequence[Tuple[str, Any]] = (),
    profile: Optional[Tuple[Sequence[float], Sequence[float]]] = None,
) -> Base: ...
def simulate(base: Base) -> Dict[str, Any]: ...
def sweep(
    base: Base,
    vary: Sequence[Tuple[str, Any]],
    start: int = 0,
    stop: Optional[int] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]: ...
def population(
    base: Base,
    n: int,
    seed: int = 1,
    groups: Sequence[str] = (),
    start: int = 0,
    stop: Optional[int] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]: ...
def population_summary(
    group: npt.NDArray[np.int32],
    foot_off_s: npt.NDArray[np.float64],
    invalid: npt.NDArray[np.bool_],
    groups: Sequence[str],
) -> Dict[str, Any]: ...
def envelope_points(
    base: Base,
    jerk: Union[str, Sequence[float]],
    max_peak: float = 6.0,
    share: Optional[float] = None,
    n: int = 500,
    seed: int = 1,
    groups: Sequence[str] = (),
    threads: Optional[int] = None,
) -> Dict[str, Any]: ...
def calibrate(
    dataset: Union[str, PathLike[str]],
    fit: Optional[Sequence[str]] = None,
    cross_validate: bool = False,
    threads: Optional[int] = None,
) -> Dict[str, Any]: ...
def keys() -> List[Dict[str, Any]]: ...
def presets() -> Dict[str, List[Dict[str, Any]]]: ...
def schema() -> Dict[str, List[str]]: ...
def upright_version() -> str: ...
