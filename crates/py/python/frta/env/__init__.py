"""The paper's worlds as a PettingZoo environment: ``TokenEnv``, an ``AECEnv`` whose turn is
the token's. At each step exactly one robot acts, the token's holder: it takes one of the
candidate tasks or ends its visit. The radio, arriving tasks, failures, motion and the
metrics are the Rust simulator's, as ``frta.simulate`` runs them; ``frta.env.policies`` plays
FRTA and the paper's other methods through the same actions, so a learned allocator is
measured against them on equal terms.

Needs ``pettingzoo`` and ``gymnasium`` (``pip install "./crates/py[env]"`` from a checkout:
nothing is published yet); rendering needs ``matplotlib``.

>>> import frta, frta.env
>>> env = frta.env.TokenEnv(frta.Scenario.paper_instance(1))
>>> env.reset(seed=7)
>>> env.agent_selection in env.agents
True
"""

from __future__ import annotations

import numbers
import warnings
from typing import Any, Optional

try:
    import gymnasium
    import numpy as np
    import numpy.typing as npt
    from pettingzoo import AECEnv
except ImportError as e:  # pragma: no cover - exercised only without the extras
    raise ImportError(
        "frta.env needs pettingzoo and gymnasium: pip install pettingzoo gymnasium "
        '(or, from a checkout, pip install "./crates/py[env]")'
    ) from e

from .. import PAPER_SEED, RunReport, Scenario, SimConfig, _config_json, _native, run_seed
from .._native import EnvError

__all__ = ["EnvError", "TokenEnv", "PAPER_PICKS", "policies"]

#: The paper's per-visit limit: a holder takes at most two tasks (FRTA, FIA, IFIS).
PAPER_PICKS: int = 2


class TokenEnv(AECEnv):  # type: ignore[misc]  # pettingzoo ships no types
    """The token's world as an Agent Environment Cycle.

    - Agents ``"robot_0"``, ``"robot_1"``, ... (the scenario's robots, in order).
      ``agent_selection`` is the token's holder, except that a terminated or truncated agent
      is selected first and must be stepped with ``None`` (PettingZoo's rule).
    - Observation (``observation_space(agent)``, a ``gymnasium.spaces.Dict``):
      ``"robot"`` (7 float32: position x, y; planned position x, y; available resource;
      speed; busy), ``"affinity"`` (float32, one per target type), ``"tasks"`` (``(K, 6)``
      float32: per candidate its position relative to the planned position, target type,
      execution ticks, the robot's affinity and cost for it; zero rows pad), and
      ``"action_mask"`` (``K + 1`` int8: the candidates the holder may take, Eq. 5 and
      Eq. 7 along its picks so far, and ``K``, ending the visit; all zero for the others).
      The candidates are the token's unallocated tasks in token order (``K`` = the
      scenario's task count) when ``max_candidates`` is ``None``, else the ``K`` nearest to
      the planned position, nearest first (ties in token order). After a pick the holder's
      planned position, resource and candidates move on along its chain.
    - Action ``Discrete(K + 1)``: take candidate ``i``, or ``K`` to end the visit. The holder
      acts until it ends its visit, reaches ``max_picks`` (the paper's two; ``None``: no
      limit) or may take nothing more. A masked action raises ``EnvError``.
    - Rewards: the common capability (spec section 7) of each task when it completes,
      credited to the robot that completed it (``team_reward=True``: every agent receives
      the team's). A failed robot is terminated; when every task is done every agent is
      terminated; when the mission's time runs out (the run reaches the mission's ticks:
      a robot's resource is the mission's time) they are truncated; when the run ends
      earlier because nothing more can happen (no robot left that can take a task) they
      are terminated.
    - ``reset(seed=S, options={"run": R})`` starts the run ``frta.simulate(seed=S, run=R)``
      makes (``R`` defaults to 0). ``seed=None`` takes run ``R`` (the next one after the
      last reset's, 0 at first) of the paper's master seed: ``seed = frta.run_seed(
      frta.PAPER_SEED, R)``.
    - ``report()`` is the run's ``frta.RunReport`` (its ``algorithm`` is ``"TokenEnv"``).
    """

    metadata: dict[str, Any] = {"name": "frta_token_v0", "render_modes": ["rgb_array"], "is_parallelizable": False}

    def __init__(
        self,
        scenario: Scenario,
        *,
        config: Optional[SimConfig] = None,
        dynamic: bool = False,
        max_candidates: Optional[int] = None,
        team_reward: bool = False,
        render_mode: Optional[str] = None,
        max_picks: Optional[int] = PAPER_PICKS,
    ) -> None:
        super().__init__()
        if not isinstance(scenario, Scenario):
            raise EnvError(f"scenario must be a frta.Scenario, got {type(scenario).__name__}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise EnvError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        for name, value in (("max_candidates", max_candidates), ("max_picks", max_picks)):
            if value is not None and (isinstance(value, bool) or not isinstance(value, numbers.Integral)):
                raise EnvError(f"{name} must be an int or None, got {value!r}")
        self._core = _native.EnvCore(
            scenario, _config_json(config), bool(dynamic),
            None if max_candidates is None else int(max_candidates),
            None if max_picks is None else int(max_picks),
        )
        self.scenario = scenario
        self.team_reward = bool(team_reward)
        self.render_mode = render_mode
        self.possible_agents = [f"robot_{i}" for i in range(self._core.robot_count)]
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.observation_spaces = {a: self._observation_space() for a in self.possible_agents}
        k = self._core.slots
        self.action_spaces = {a: gymnasium.spaces.Discrete(k + 1) for a in self.possible_agents}
        self.agents: list[str] = []
        self._run = -1
        self._seed: Optional[int] = None
        self._deferred: list[int] = []

    def _observation_space(self) -> gymnasium.spaces.Dict:
        b = self._core.bounds()
        k = self._core.slots

        def box(name: str, shape: tuple[int, ...], dtype: Any = np.float32) -> gymnasium.spaces.Box:
            low, high = (np.asarray(v, dtype=np.float64).reshape(shape) for v in b[name])
            return gymnasium.spaces.Box(low.astype(dtype), high.astype(dtype), shape, dtype)

        return gymnasium.spaces.Dict({
            "robot": box("robot", (7,)),
            "affinity": box("affinity", (len(b["affinity"][0]),)),
            "tasks": box("tasks", (k, 6)),
            "action_mask": box("action_mask", (k + 1,), np.int8),
        })

    def observation_space(self, agent: str) -> gymnasium.spaces.Dict:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> gymnasium.spaces.Discrete:
        return self.action_spaces[agent]

    def reset(self, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None) -> None:
        options = dict(options or {})
        run = options.pop("run", None)
        if options:
            warnings.warn(f"TokenEnv.reset ignores the options {sorted(options)} (it knows 'run')")
        if run is None:
            run = 0 if seed is not None else self._run + 1
        if isinstance(run, bool) or not isinstance(run, numbers.Integral) or run < 0:
            raise EnvError(f"options['run'] must be a non-negative int, got {run!r}")
        if seed is None:
            seed = run_seed(PAPER_SEED, int(run))
        completions, failed, end = self._core.reset(int(seed), int(run))
        self._seed, self._run = int(seed), int(run)
        self.agents = self.possible_agents[:]
        self.rewards = dict.fromkeys(self.agents, 0.0)
        self._cumulative_rewards = dict.fromkeys(self.agents, 0.0)
        self.terminations = dict.fromkeys(self.agents, False)
        self.truncations = dict.fromkeys(self.agents, False)
        self.infos: dict[str, dict[str, Any]] = {a: {} for a in self.agents}
        # PettingZoo wants no agent done at reset: failures before the first visit are told
        # with the first step.
        self._deferred = list(failed)
        holder = self._core.holder()
        self.agent_selection = self.agents[holder if holder is not None else 0]
        if end is not None:
            self._apply(([], [], end))

    def observe(self, agent: str) -> dict[str, Any]:
        index = self._index.get(agent)
        if index is None:
            raise EnvError(f"no agent is called {agent!r} (they are robot_0 to robot_{len(self._index) - 1})")
        return self._core.observe(index)

    def step(self, action: Any) -> None:
        if not self.agents:
            raise EnvError("the episode has ended (or never began): reset() starts one")
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            if action is not None:
                raise EnvError(f"{agent} is done: its only action is None")
            self._was_dead_step(None)
            return
        if action is None or isinstance(action, bool) or not isinstance(action, numbers.Integral):
            raise EnvError(f"an action is an int of Discrete({self._core.slots + 1}), got {action!r}")
        if not 0 <= int(action) <= self._core.slots:
            raise EnvError(f"action {action} is outside Discrete({self._core.slots + 1})")
        self._cumulative_rewards[agent] = 0.0
        self._apply(self._core.step(int(action)))

    def _apply(self, events: tuple[list[tuple[int, float]], list[int], Optional[str]]) -> None:
        completions, failed, end = events
        if self._deferred:
            failed, self._deferred = self._deferred + list(failed), []
        rewards = dict.fromkeys(self.agents, 0.0)
        names = self.possible_agents
        if self.team_reward:
            total = float(sum(r for _, r in completions))
            for a in rewards:
                rewards[a] = total
        else:
            for robot, r in completions:
                if names[robot] in rewards:
                    rewards[names[robot]] += r
        self.rewards = rewards
        for robot in failed:
            if names[robot] in self.terminations:
                self.terminations[names[robot]] = True
        if end is not None:
            done = self.truncations if end == "truncated" else self.terminations
            for a in self.agents:
                if not self.terminations[a]:
                    done[a] = True
        self._accumulate_rewards()
        holder = self._core.holder()
        if holder is not None:
            self.agent_selection = names[holder]
        self._deads_step_first()

    def report(self) -> RunReport:
        """The run's report (at the episode's end, the run's whole report)."""
        return RunReport(self._core.report())

    def suggested_action(self, algorithm: Any) -> int:
        """The action that plays ``algorithm``'s (a name of ``frta.ALGORITHMS`` or a
        ``frta.Allocator``) choice for the open visit: the slot of its next pick, or ``K``
        once its picks are made or its next is not among the slots shown. The allocator is
        asked once per visit, drawing from the run's allocation stream as ``frta.simulate``
        asks it, so playing it from the first step of each visit is its run."""
        return self._core.suggested_action(algorithm)

    def render(self) -> Optional[npt.NDArray[np.uint8]]:
        if self.render_mode is None:
            gymnasium.logger.warn("TokenEnv.render without a render_mode: give render_mode='rgb_array'")
            return None
        from ._render import rgb_array

        return rgb_array(self._core.frame())

    def close(self) -> None:
        self.agents = []

    def __str__(self) -> str:
        return "frta_token_v0"


from . import policies  # noqa: E402  (it imports TokenEnv)
