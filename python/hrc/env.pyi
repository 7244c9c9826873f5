from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union
import os

import numpy

from . import Layout

Observation = Dict[str, numpy.ndarray]
Info = Dict[str, Any]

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
    stand: int
    action_space: Dict[str, Any]
    observation_space: Dict[str, Dict[str, Any]]
    def __init__(self, layouts: Union[None, Layout, Sequence[Layout], str, os.PathLike] = ..., human: str = ...,
                 seed: Optional[int] = ..., belief: bool = ..., history: int = ..., dt: float = ...,
                 time_limit: float = ..., inference: Optional[Dict[str, Any]] = ..., decisions: str = ...,
                 **human_options: Any) -> None: ...
    def reset(self, seed: Optional[int] = ..., options: Optional[Dict[str, Any]] = ...) -> Tuple[Observation, Info]: ...
    def step(self, action: int) -> Tuple[Observation, float, bool, bool, Info]: ...
    def action_mask(self) -> numpy.ndarray: ...
    @property
    def layout(self) -> Layout: ...

def as_gymnasium(env: Collaboration) -> Any: ...

def register() -> List[str]: ...

class HrcRobot:
    env: Collaboration
    kind: str
    def __init__(self, env: Collaboration, kind: str) -> None: ...
    def __call__(self, observation: Observation, info: Info) -> int: ...
