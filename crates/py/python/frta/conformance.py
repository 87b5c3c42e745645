"""The conformance suite of allocators, the one the Rust allocators pass.

``check(allocator, cases=200, seed=7)`` runs the allocator on ``cases`` random seeded
situations and verifies its contract: picks are candidates, without duplicates, of affinity
above 0 (Eq. 5), within the available resource along the chain (Eq. 7) and the per-visit
limit, each capability in [0, 1], the same draws giving the same selection, a non-empty name.
A broken rule raises ``frta.ConformanceError`` with the rule (``.rule``), the case
(``.case``), what happened (``.detail``), the situation (``.situation``: the robot and the
candidates, as plain data) and ``.draw_seed`` (the seed of the case's draws).
"""

from __future__ import annotations

from typing import Any

from . import _config_error
from . import _native
from ._native import ConformanceError

__all__ = ["check", "ConformanceError"]


def check(allocator: Any, cases: int = 200, seed: int = 7) -> None:
    """Runs the conformance suite on ``allocator`` (a ``frta.Allocator`` or an algorithm
    name); returns ``None`` when it conforms, raises ``ConformanceError`` otherwise. An
    exception raised in ``select`` propagates as it is."""
    if isinstance(cases, bool) or not isinstance(cases, int) or cases < 1:
        raise _config_error("cases", f"cases must be a positive int, got {cases!r}")
    violation = _native.conformance_check(allocator, cases, seed)
    if violation is None:
        return None
    err = ConformanceError(violation["message"])
    for key in ("rule", "case", "detail", "situation", "draw_seed"):
        setattr(err, key, violation[key])
    raise err
