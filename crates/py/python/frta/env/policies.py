"""Policies for ``TokenEnv``: callables ``policy(observation, agent, env) -> action``.

``allocator_policy(name)`` plays one of the simulator's allocators through the environment's
actions (with ``max_candidates=None`` and a ``max_picks`` that admits its picks, its episode
is exactly ``frta.simulate``'s run); ``random_policy`` takes a random unmasked action; ``play``
runs one episode with one policy for every agent.

>>> import frta, frta.env
>>> from frta.env import policies
>>> env = frta.env.TokenEnv(frta.Scenario.paper_instance(1))
>>> report = policies.play(env, policies.allocator_policy("FRTA"), seed=7)
>>> run = frta.simulate(frta.Scenario.paper_instance(1), "FRTA", seed=7)
>>> (report.completed, report.reward_sum) == (run.completed, run.reward_sum)
True
"""

from __future__ import annotations

from typing import Any, Callable, Optional

import numpy as np

from .. import ALGORITHMS, Allocator, RunReport
from .._native import EnvError

__all__ = ["Policy", "allocator_policy", "random_policy", "play"]

#: A policy: ``policy(observation, agent, env) -> action`` (``None`` for a done agent).
Policy = Callable[[dict[str, Any], str, Any], Optional[int]]


def _done(env: Any, agent: str) -> bool:
    return bool(env.terminations.get(agent) or env.truncations.get(agent))


def allocator_policy(algorithm: Any) -> Policy:
    """The policy that plays ``algorithm`` (a name of ``frta.ALGORITHMS`` or a
    ``frta.Allocator``): at each step the holder takes its allocator's next pick, then ends
    its visit. The allocator is asked at the first step of each visit, from the run's
    allocation stream, exactly as ``frta.simulate`` asks it. A pick that is not among the
    slots shown (``max_candidates`` set) ends the visit there. Called for an agent that does
    not hold the token it raises ``EnvError``."""
    if isinstance(algorithm, str):
        if algorithm not in ALGORITHMS:
            raise EnvError(f"unknown algorithm {algorithm!r} (expected one of {', '.join(ALGORITHMS)})")
    elif not isinstance(algorithm, Allocator):
        raise EnvError(f"an algorithm is a name or a frta.Allocator, got {type(algorithm).__name__}")

    def policy(observation: dict[str, Any], agent: str, env: Any) -> Optional[int]:
        if _done(env, agent):
            return None
        if agent != env.agent_selection:
            raise EnvError(f"{agent} does not hold the token: {env.agent_selection} acts now")
        return int(env.suggested_action(algorithm))

    policy.__name__ = policy.__qualname__ = f"allocator_policy({getattr(algorithm, 'name', algorithm)!r})"
    return policy


def random_policy(seed: Optional[int] = None) -> Policy:
    """A policy that takes a uniformly random unmasked action (ending the visit included),
    its draws from ``numpy.random.default_rng(seed)``."""
    rng = np.random.default_rng(seed)

    def policy(observation: dict[str, Any], agent: str, env: Any) -> Optional[int]:
        if _done(env, agent):
            return None
        legal = np.flatnonzero(observation["action_mask"])
        return int(legal[rng.integers(len(legal))])

    return policy


def play(
    env: Any, policy: Policy, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
) -> RunReport:
    """One episode of ``env`` (reset with ``seed`` and ``options``) with ``policy`` acting for
    every agent; the run's ``frta.RunReport``."""
    env.reset(seed=seed, options=options)
    for agent in env.agent_iter():
        observation, _, terminated, truncated, _ = env.last()
        env.step(None if terminated or truncated else policy(observation, agent, env))
    report: RunReport = env.report()
    return report
