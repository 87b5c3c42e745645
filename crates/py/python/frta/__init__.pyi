"""Type stubs of ``frta``."""

from typing import Any, Callable, Iterable, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import conformance as conformance
from . import fuzzy as fuzzy
from ._allocator import Allocator as Allocator
from ._native import (
    AllocatorError as AllocatorError,
    Candidates as Candidates,
    ConfigError as ConfigError,
    ConformanceError as ConformanceError,
    FuzzyError as FuzzyError,
    Robot as Robot,
    Scenario as Scenario,
    ScenarioError as ScenarioError,
    __version__ as __version__,
    run_seed as run_seed,
    task_cost as task_cost,
)

ALGORITHMS: Tuple[str, ...]
PAPER_SEED: int

AlgorithmLike = Union[str, Allocator]

class SimConfig:
    def __init__(self, **fields: Any) -> None: ...
    @classmethod
    def from_json(cls, text: str) -> SimConfig: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    def __getattr__(self, name: str) -> Any: ...

class RunReport:
    scenario: str
    algorithm: str
    run: int
    seed: int
    completed: int
    tasks: int
    completed_pct: float
    normalized_affinity: float
    reward_sum: float
    resource_utilization: float
    messages: int
    runtime_ms: float
    per_type: list[dict[str, int]]
    distance_travelled: float
    idle_ticks: int
    failures: int
    released_tasks: int
    reallocated_tasks: int
    last_completion_tick: Optional[int]
    ticks: int
    evaluations: int
    retransmissions: int
    ticks_in_flight: int
    ticks_stalled: int
    tasks_missed: int
    claim_latency_mean: float
    claim_latency_p95: float
    completion_latency_mean: float
    completion_latency_p95: float
    def __init__(self, fields: dict[str, Any]) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __getattr__(self, name: str) -> Any: ...

def simulate(
    scenario: Scenario,
    algorithm: AlgorithmLike,
    *,
    seed: int,
    run: int = 0,
    dynamic: bool = False,
    config: Optional[SimConfig] = None,
) -> RunReport: ...

class World:
    def __init__(
        self,
        scenario: Scenario,
        algorithm: AlgorithmLike,
        *,
        seed: int,
        run: int = 0,
        dynamic: bool = False,
        config: Optional[SimConfig] = None,
    ) -> None: ...
    def step(self) -> bool: ...
    @property
    def tick(self) -> int: ...
    @property
    def is_done(self) -> bool: ...
    def robot_positions(self) -> npt.NDArray[np.float64]: ...
    def task_status(self) -> list[str]: ...
    def report(self) -> RunReport: ...
    def run(self) -> RunReport: ...

class Results:
    def to_records(self) -> list[dict[str, Any]]: ...
    def to_pandas(self) -> Any: ...
    def to_json(self) -> str: ...
    def __len__(self) -> int: ...

class PaperResults:
    results: Results
    claims: list[dict[str, Any]]

def experiment(
    scenarios: Union[Scenario, Iterable[Scenario]],
    algorithms: Union[AlgorithmLike, Iterable[AlgorithmLike]],
    *,
    runs: int,
    seed: int,
    dynamic: bool = False,
    config: Optional[SimConfig] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Results: ...
def reproduce_paper(
    runs: int = 100,
    seed: Optional[int] = None,
    *,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> PaperResults: ...
