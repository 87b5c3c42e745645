"""Allocators written in Python: in runs, in the conformance suite, and when they fail."""

import traceback

import numpy as np
import pytest

import frta


class NearestFeasible(frta.Allocator):
    """The nearest task the robot can still afford, then the nearest to that one: at most two,
    never a task of affinity 0."""

    name = "nearest"
    max_picks = 2

    def select(self, robot, candidates, rng):
        left = robot.available
        at, busy = robot.planned, robot.busy
        chosen = []
        free = [i for i in range(len(candidates)) if robot.affinity[candidates.target_types[i]] > 0]
        while free and len(chosen) < self.max_picks:
            d = [np.hypot(*(candidates.positions[i] - at)) for i in free]
            order = [free[k] for k in np.argsort(d, kind="stable")]
            for i in order:
                cost = frta.task_cost(at, tuple(candidates.positions[i]), busy=busy, speed=robot.speed,
                                      execution_ticks=int(candidates.execution_ticks[i]))
                if cost <= left:
                    left -= cost
                    at, busy = tuple(candidates.positions[i]), True
                    chosen.append(int(candidates.ids[i]))
                    free.remove(i)
                    break
            else:
                break
        return chosen


class Greedy(NearestFeasible):
    """Takes the three nearest tasks whatever they cost: over-commits its resource."""

    name = "greedy-overcommit"
    max_picks = 3

    def select(self, robot, candidates, rng):
        d = np.hypot(*(candidates.positions - np.array(robot.planned)).T)
        return [int(candidates.ids[i]) for i in np.argsort(d, kind="stable")[:3]]


class RandomPick(frta.Allocator):
    """One candidate drawn with the visit's generator."""

    name = "random"
    max_picks = 1

    def select(self, robot, candidates, rng):
        if len(candidates) == 0:
            return []
        i = int(rng.integers(len(candidates)))
        if robot.affinity[candidates.target_types[i]] <= 0:
            return []
        cost = frta.task_cost(robot.planned, tuple(candidates.positions[i]), busy=robot.busy,
                              speed=robot.speed, execution_ticks=int(candidates.execution_ticks[i]))
        return [(int(candidates.ids[i]), 0.5)] if cost <= robot.available else []


class Explodes(frta.Allocator):
    name = "explodes"
    max_picks = 2

    def __init__(self, after):
        self.calls = 0
        self.after = after

    def select(self, robot, candidates, rng):
        self.calls += 1
        if self.calls > self.after:
            raise KeyError("the allocator's own failure")
        return []


def test_a_nearest_feasible_allocator_conforms():
    frta.conformance.check(NearestFeasible(), cases=200, seed=7)
    frta.conformance.check(RandomPick(), cases=100, seed=3)
    frta.conformance.check("FRTA", cases=50)


def test_an_overcommitting_allocator_fails_with_the_rule_and_the_situation():
    with pytest.raises(frta.ConformanceError) as e:
        frta.conformance.check(Greedy(), cases=200, seed=7)
    v = e.value
    assert "resource" in v.rule or "Eq. 7" in v.rule or "affinity" in v.rule, v.rule
    assert v.situation is not None and "tasks" in v.situation and "available" in v.situation
    assert isinstance(v.draw_seed, int) and isinstance(v.case, int)


def test_the_suite_finds_each_broken_rule():
    class Duplicates(NearestFeasible):
        name = "dup"

        def select(self, robot, candidates, rng):
            picks = super().select(robot, candidates, rng)
            return picks[:1] * 2

    class TooMany(NearestFeasible):
        name = "too-many"
        max_picks = 1

        def select(self, robot, candidates, rng):
            self.max_picks = 2
            try:
                return super().select(robot, candidates, rng)
            finally:
                self.max_picks = 1

    class Unseeded(NearestFeasible):
        name = "unseeded"
        _calls = 0

        def select(self, robot, candidates, rng):
            Unseeded._calls += 1
            picks = super().select(robot, candidates, rng)
            return picks[: Unseeded._calls % 2]

    class BadCapability(NearestFeasible):
        name = "bad-capability"

        def select(self, robot, candidates, rng):
            return [(i, 1.5) for i in super().select(robot, candidates, rng)]

    for broken in (Duplicates(), TooMany(), Unseeded(), BadCapability()):
        with pytest.raises(frta.ConformanceError):
            frta.conformance.check(broken, cases=200, seed=7)


def test_a_python_allocator_runs_like_a_rust_one():
    s = frta.Scenario.paper_instance(1)
    a = frta.simulate(s, NearestFeasible(), seed=5)
    assert a.algorithm == "nearest" and a.completed > 0
    w = frta.World(s, NearestFeasible(), seed=5)
    rep = w.run()
    da, dw = a.to_dict(), rep.to_dict()
    da.pop("runtime_ms"), dw.pop("runtime_ms")
    assert da == dw
    res = frta.experiment(s, [NearestFeasible(), "FRTA"], runs=4, seed=2, threads=2)
    assert [r["algorithm"] for r in res.to_records()] == ["nearest", "FRTA"]


def test_the_visit_generator_makes_runs_reproducible_on_any_thread_count():
    s = frta.Scenario.paper_instance(2)
    a = frta.simulate(s, RandomPick(), seed=8, dynamic=True).to_dict()
    b = frta.simulate(s, RandomPick(), seed=8, dynamic=True).to_dict()
    c = frta.simulate(s, RandomPick(), seed=9, dynamic=True).to_dict()
    for d in (a, b, c):
        d.pop("runtime_ms")
    assert a == b and a != c
    one = frta.experiment(s, RandomPick(), runs=6, seed=4, threads=1).to_records()
    two = frta.experiment(s, RandomPick(), runs=6, seed=4, threads=2).to_records()
    key = lambda rs: [{k: v for k, v in r.items() if "runtime" not in k} for r in rs]
    assert key(one) == key(two)


def test_an_exception_in_select_ends_the_run_with_it():
    s = frta.Scenario.paper_instance(1)
    with pytest.raises(KeyError, match="own failure") as e:
        frta.simulate(s, Explodes(after=3), seed=1)
    frames = traceback.extract_tb(e.value.__traceback__)
    assert any(f.name == "select" for f in frames), frames
    w = frta.World(s, Explodes(after=0), seed=1)
    with pytest.raises(KeyError):
        while w.step():
            pass
    with pytest.raises(KeyError):
        frta.experiment(s, Explodes(after=5), runs=4, seed=1)
    with pytest.raises(KeyError):
        frta.conformance.check(Explodes(after=2))


def test_bad_allocators_are_refused_clearly():
    s = frta.Scenario.paper_instance(1)

    class NotACandidate(frta.Allocator):
        name = "liar"

        def select(self, robot, candidates, rng):
            return [10**6]

    class NotIds(frta.Allocator):
        name = "words"

        def select(self, robot, candidates, rng):
            return ["first"]

    class NoName(frta.Allocator):
        name = ""

    class Endless(frta.Allocator):
        name = "endless"

        def select(self, robot, candidates, rng):
            import itertools

            return (int(candidates.ids[0]) for _ in itertools.count())

    for bad in (NotACandidate(), NotIds(), Endless()):
        with pytest.raises(frta.AllocatorError):
            frta.simulate(s, bad, seed=1)
    with pytest.raises(frta.AllocatorError):
        frta.simulate(s, NoName(), seed=1)
    with pytest.raises(NotImplementedError):
        frta.simulate(s, frta.Allocator(), seed=1)


def test_the_candidates_are_read_only():
    seen = {}

    class Peek(frta.Allocator):
        name = "peek"

        def select(self, robot, candidates, rng):
            seen["c"] = candidates
            seen["r"] = robot
            return []

    frta.simulate(frta.Scenario.paper_instance(1), Peek(), seed=1)
    c = seen["c"]
    assert c.positions.shape == (len(c), 2)
    with pytest.raises(ValueError):
        c.positions[0, 0] = 1.0
    with pytest.raises(ValueError):
        seen["r"].affinity[0] = 2.0
