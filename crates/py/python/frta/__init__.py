"""frta: fuzzy response threshold task allocation for heterogeneous multi-robot teams.

The Rust workspace's core as a Python package: the exact fuzzy engine (``frta.fuzzy``), the
seeded simulator (``simulate``, ``World``), the paper's experiments (``experiment``,
``reproduce_paper``) and allocators written in Python (``Allocator``, ``conformance``).

>>> import frta
>>> report = frta.simulate(frta.Scenario.paper_instance(1), "FRTA", seed=frta.run_seed(1, 0))
>>> 0 <= report.completed_pct <= 100
True
"""

from __future__ import annotations

import json as _json
from typing import TYPE_CHECKING, Any, Callable, Iterable, Optional, Union

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

from . import _native
from ._native import (
    AllocatorError,
    Candidates,
    ConfigError,
    ConformanceError,
    FuzzyError,
    Robot,
    Scenario,
    ScenarioError,
    __version__,
    run_seed,
    task_cost,
)
from ._allocator import Allocator

__all__ = [
    "ALGORITHMS",
    "Allocator",
    "AllocatorError",
    "Candidates",
    "ConfigError",
    "ConformanceError",
    "FuzzyError",
    "PaperResults",
    "Results",
    "Robot",
    "RunReport",
    "Scenario",
    "ScenarioError",
    "SimConfig",
    "World",
    "__version__",
    "conformance",
    "experiment",
    "fuzzy",
    "reproduce_paper",
    "run_seed",
    "simulate",
    "task_cost",
]

#: The algorithm names ``simulate``, ``World`` and ``experiment`` accept: the paper's six, then
#: the named variants.
ALGORITHMS: tuple[str, ...] = tuple(_native.ALGORITHMS)

#: The master seed of the paper's reproduction (``reproduce_paper --seed``'s default).
PAPER_SEED: int = _native.PAPER_SEED


def _config_error(field: str, message: str) -> ConfigError:
    """A ``ConfigError`` naming ``field``, as the native ones do."""
    e = ConfigError(message)
    e.field = field
    return e


class _Record:
    """Immutable named fields read as attributes (the base of SimConfig and RunReport)."""

    __slots__ = ("_fields",)

    def __init__(self, fields: dict[str, Any]) -> None:
        object.__setattr__(self, "_fields", fields)

    def to_dict(self) -> dict[str, Any]:
        """Every field (a copy), as the JSON form holds it."""
        copy: dict[str, Any] = _json.loads(_json.dumps(self._fields))
        return copy

    def __getattr__(self, name: str) -> Any:
        if name == "_fields":  # unset (a failed __init__): no recursion through this method
            raise AttributeError(name)
        try:
            return self._fields[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and self._fields == other._fields

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._fields))


class SimConfig(_Record):
    """Settings of a run beyond the scenario and the algorithm.

    Keyword arguments are the fields of the Rust ``SimConfig``'s JSON form (``failures``,
    ``arrival``, ``cost``, ``measure_runtime``, ``pass_timing``, ``failure_scope``,
    ``partial_work``, ``release``, ``reward``, ``utilization``, ``comm``, ``arrivals``,
    ``tokens``, ``task_index``, ``coordination``, ``valuation``, ``count_bytes``), in that
    form; the rest keep the paper's defaults. Checked at
    once: a bad value raises ``ConfigError`` (a ``ValueError``) whose ``field`` names it.

    >>> SimConfig(comm={"range": 150.0, "loss": 0.1}).comm["loss"]
    0.1
    >>> SimConfig(reward="own").reward
    'own'
    >>> SimConfig(coordination={"protocol": "cbba"}).coordination["bundle"]
    2
    """

    __slots__ = ()

    def __init__(self, **fields: Any) -> None:
        super().__init__(_json.loads(_native.sim_config(_json.dumps(fields))))

    @classmethod
    def from_json(cls, text: str) -> "SimConfig":
        """A configuration from the JSON form (a whole one or some of its fields)."""
        try:
            fields = _json.loads(text)
        except ValueError as e:
            raise _config_error("config", f"the settings are not JSON: {e}") from None
        if not isinstance(fields, dict):
            raise _config_error("config", "the settings are not a JSON object")
        return cls(**fields)

    def to_json(self) -> str:
        """The JSON form (``SimConfig.from_json`` reads it back)."""
        return _json.dumps(self._fields)

    def __repr__(self) -> str:
        return f"SimConfig({self._fields!r})"


class RunReport(_Record):
    """What one run measured: the Rust ``RunReport``'s fields as attributes, by their names
    (``completed_pct``, ``completed``, ``messages``, ``reward_sum``, ``normalized_affinity``,
    ``resource_utilization``, ``per_type``, ...)."""

    __slots__ = ()

    # The fields every report has (read through ``__getattr__``; listed for type checkers).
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

    def __repr__(self) -> str:
        f = self._fields
        return (
            f"RunReport(scenario={f['scenario']!r}, algorithm={f['algorithm']!r}, run={f['run']}, "
            f"completed={f['completed']}/{f['tasks']}, reward_sum={f['reward_sum']:.4f})"
        )


AlgorithmLike = Union[str, Allocator]


def _config_json(config: Optional[SimConfig]) -> Optional[str]:
    if config is None:
        return None
    if not isinstance(config, SimConfig):
        raise _config_error("config", f"config must be a frta.SimConfig, got {type(config).__name__}")
    return config.to_json()


def simulate(
    scenario: Scenario,
    algorithm: AlgorithmLike,
    *,
    seed: int,
    run: int = 0,
    dynamic: bool = False,
    config: Optional[SimConfig] = None,
) -> RunReport:
    """One run of ``scenario`` with ``algorithm`` (a name of ``ALGORITHMS`` or an
    ``Allocator``), its streams from ``seed`` (the run's own seed: ``run_seed(master, run)``
    for run ``run`` of an experiment), ``run`` its index. ``dynamic`` adds the paper's robot
    failures. The same numbers as the Rust ``frta_sim::simulate``, bit for bit; with more than
    one token (``config.tokens``), the regions are run as in Rust."""
    return RunReport(_native.simulate(scenario, algorithm, seed, run, dynamic, _config_json(config)))


class World:
    """A run stepped tick by tick (the one-token world): stepping it to the end gives the
    report ``simulate`` gives."""

    __slots__ = ("_world",)

    def __init__(
        self,
        scenario: Scenario,
        algorithm: AlgorithmLike,
        *,
        seed: int,
        run: int = 0,
        dynamic: bool = False,
        config: Optional[SimConfig] = None,
    ) -> None:
        self._world = _native.World(scenario, algorithm, seed, run, dynamic, _config_json(config))

    def step(self) -> bool:
        """Simulates one tick; whether the run goes on (False once it has ended)."""
        return self._world.step()

    @property
    def tick(self) -> int:
        """The ticks simulated so far."""
        return self._world.tick

    @property
    def is_done(self) -> bool:
        """Whether the run has ended."""
        return self._world.is_done

    def robot_positions(self) -> npt.NDArray[np.float64]:
        """The robots' positions, a NumPy array of shape ``(robots, 2)``."""
        return self._world.robot_positions()

    def task_status(self) -> list[str]:
        """One status per task: ``"pending"`` (not yet arrived), ``"open"``, ``"claimed"``,
        ``"completed"`` or ``"missed"``."""
        return self._world.task_status()

    def report(self) -> RunReport:
        """The run's report so far (at the end, ``simulate``'s)."""
        return RunReport(self._world.report())

    def run(self) -> RunReport:
        """Steps to the end and returns the report."""
        while self._world.step():
            pass
        return self.report()


class Results:
    """What an experiment measured: one cell per scenario, condition and algorithm."""

    __slots__ = ("_json", "_records")

    def __init__(self, text: str, records: list[dict[str, Any]]) -> None:
        self._json = text
        self._records = records

    def to_records(self) -> list[dict[str, Any]]:
        """One flat dict per cell: ``scenario``, ``condition``, ``algorithm``, ``runs``, and
        ``<metric>_mean``, ``<metric>_sd`` (and ``<metric>_ci95``) for every metric of
        ``results.json``."""
        return [dict(r) for r in self._records]

    def to_pandas(self) -> Any:
        """The records as a ``pandas.DataFrame`` (pandas must be installed)."""
        try:
            import pandas
        except ImportError as e:
            raise ImportError("Results.to_pandas needs pandas: pip install pandas") from e
        return pandas.DataFrame(self.to_records())

    def to_json(self) -> str:
        """The Rust ``results.json`` (what ``run_scenario --out`` writes; the same bytes
        but the run times)."""
        return self._json

    def __len__(self) -> int:
        return len(self._records)

    def __repr__(self) -> str:
        return f"Results({len(self._records)} cells)"


class PaperResults:
    """The paper's reproduction: ``results`` (a ``Results``) and ``claims`` (one dict per
    stated comparison: ``id``, ``text``, ``reproduced`` (True, False or None when it could not
    be checked) and its ``checks``)."""

    __slots__ = ("results", "claims")

    def __init__(self, results: Results, claims: list[dict[str, Any]]) -> None:
        self.results = results
        self.claims = claims

    def __repr__(self) -> str:
        done = sum(1 for c in self.claims if c["reproduced"])
        return f"PaperResults({len(self.results)} cells, {done} of {len(self.claims)} claims reproduced)"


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
) -> Results:
    """Every scenario with every algorithm, ``runs`` runs each; ``seed`` is the master seed
    (as ``run_scenario --seed``). The runs execute on all cores (``threads`` to choose) with the
    GIL released; the results are the same for any ``threads``. Ctrl-C stops it within a
    second (``KeyboardInterrupt``). ``progress(done, total)`` is called as runs finish."""
    if isinstance(scenarios, Scenario):
        scenarios = [scenarios]
    if isinstance(algorithms, (str, Allocator)):
        algorithms = [algorithms]
    text, records = _native.experiment(
        list(scenarios), list(algorithms), runs, seed, dynamic, _config_json(config), threads, progress
    )
    return Results(text, records)


def reproduce_paper(
    runs: int = 100,
    seed: Optional[int] = None,
    *,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> PaperResults:
    """The paper's experiments (instances 1-4, static and dynamic, its six algorithms,
    ``runs`` each; ``seed`` defaults to ``PAPER_SEED``), with the verdict on each of its
    stated comparisons: what ``cargo run --release --example reproduce_paper`` computes."""
    text, records, claims = _native.reproduce_paper(runs, seed, threads, progress)
    return PaperResults(Results(text, records), claims)


from . import conformance, fuzzy  # noqa: E402  (they import the names above)
