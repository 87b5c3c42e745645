"""The base class of allocators written in Python."""

from __future__ import annotations

from typing import Any, Iterable, Optional, Tuple, Union


class Allocator:
    """An allocator written in Python: subclass it, set ``name`` and ``max_picks``, and
    write ``select``. An instance is accepted wherever an algorithm name is (``simulate``,
    ``World``, ``experiment``) and by ``frta.conformance.check``.

    ``select(robot, candidates, rng)`` is called at each token visit of a robot:

    - ``robot``: the token's holder: ``.id``, ``.position`` and ``.planned`` (``(x, y)``: now,
      and after its scheduled work), ``.available`` (resource still free, in ticks),
      ``.speed``, ``.busy``, ``.affinity`` (one value per target type);
    - ``candidates``: the token's unallocated tasks in token order, read-only NumPy arrays:
      ``.ids``, ``.positions`` (shape ``(n, 2)``), ``.target_types``, ``.execution_ticks``,
      ``.stimuli``;
    - ``rng``: a ``numpy.random.Generator`` set from the run's allocation stream at each
      visit, so that a run with the same seed draws the same numbers.

    It returns the ids of the tasks the robot takes, in the order it will do them (or
    ``(id, capability)`` pairs; a bare id's capability is 0, which only the ``reward="own"``
    reading uses). The cost of each pick is measured by the simulator along the chain (the
    paper's cost model, from the planned position); the picks must fit the available resource
    (Eq. 7), have affinity above 0 (Eq. 5), and number at most ``max_picks`` (``None``: no
    limit). ``frta.conformance.check`` verifies all of it. An exception raised in ``select``
    ends the run with that exception.

    >>> import frta
    >>> class Nearest(frta.Allocator):
    ...     name = "nearest"
    ...     max_picks = 1
    ...     def select(self, robot, candidates, rng):
    ...         return []
    >>> frta.conformance.check(Nearest(), cases=20)
    """

    #: The allocator's name (reports and results name it so).
    name: str = "python"
    #: The most tasks one visit may take (``None``: no limit).
    max_picks: Optional[int] = 2

    def select(self, robot: Any, candidates: Any, rng: Any) -> Iterable[Union[int, Tuple[int, float]]]:
        """The tasks ``robot`` takes of ``candidates`` (see the class)."""
        raise NotImplementedError(f"{type(self).__name__}.select")

    def __repr__(self) -> str:
        return f"<frta.Allocator {self.name!r} (max_picks={self.max_picks})>"
