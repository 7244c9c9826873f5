from typing import Any, Dict, List, Optional, Sequence, Tuple, Union
import os

import numpy

from . import Layout

_Observation = Dict[str, numpy.ndarray]
_Info = Dict[str, Any]

OBSERVATIONS: Tuple[str, ...]
SLOT_FEATURES: Tuple[str, ...]
RESET_OPTIONS: Tuple[str, ...]

def slot_order(layout: Layout) -> List[int]: ...

class Collaboration:
    layouts: List[Layout]
    human: str
    human_options: Dict[str, Any]
    belief: bool
    history: int
    dt: float
    time_limit: float
    inference: Dict[str, Any]
    decisions: str
    observation: str
    max_tasks: int
    stand: int
    action_space: Dict[str, Any]
    observation_space: Dict[str, Dict[str, Any]]
    global_features: Tuple[str, ...]
    slot_features: Tuple[str, ...]
    def __init__(self, layouts: Union[None, Layout, Sequence[Layout], str, os.PathLike[str]] = ...,
                 human: str = ..., seed: Optional[int] = ..., belief: bool = ..., history: int = ...,
                 dt: float = ..., time_limit: float = ..., inference: Optional[Dict[str, Any]] = ...,
                 decisions: str = ..., observation: str = ..., max_tasks: Optional[int] = ...,
                 **human_options: Any) -> None: ...
    def reset(self, seed: Optional[int] = ..., options: Optional[Dict[str, Any]] = ...) -> Tuple[_Observation, _Info]: ...
    def step(self, action: int) -> Tuple[_Observation, float, bool, bool, _Info]: ...
    def action_mask(self) -> numpy.ndarray: ...
    @property
    def layout(self) -> Layout: ...
    @property
    def slots(self) -> List[int]: ...
    def __getstate__(self) -> Dict[str, Any]: ...
    def __setstate__(self, state: Dict[str, Any]) -> None: ...
    def __deepcopy__(self, memo: Dict[int, Any]) -> "Collaboration": ...

def as_gymnasium(env: Collaboration) -> Any: ...

def register() -> List[str]: ...

class HrcRobot:
    env: Collaboration
    kind: str
    def __init__(self, env: Collaboration, kind: str) -> None: ...
    def __call__(self, observation: _Observation, info: _Info) -> int: ...
