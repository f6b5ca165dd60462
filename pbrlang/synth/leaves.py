"""PBR_Prog searches on leaf sketches, kept alive between MCTS visits.

PBR_Sket measures a leaf sketch by ``q = PBR_Prog(e, leaf, Q, xi)`` and, when it
samples the leaf again, resumes the leaf's own queue Q (§4.2).  A
:class:`LeafSearches` owns those searches: :class:`SerialLeaves` in this process,
:class:`~pbrlang.parallel.PoolLeaves` spread over worker processes.  Each
search is deterministic for its candidate budgets, so both give the same results.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Protocol

from pbrlang.domains.base import Domain, make
from pbrlang.synth.complete import PBRProg, SearchConfig, SearchStats
from pbrlang.synth.enum import EnumR
from pbrlang.synth.loop import Status
from pbrlang.synth.program import Program
from pbrlang.synth.sketch import to_program


@dataclass
class LeafReport:
    """What one simulation (a PBR_Prog run on a leaf) reports back to the tree."""

    leaf: tuple
    quality: float
    """q(e, leaf): the best EVAL reward PBR_Prog has reached on the leaf so far."""
    status: Status
    """The PBR_Prog status: solved, budget or exhausted (interrupted: the run was cut
    short by its time budget or a stop, and its search ends)."""
    program: Program
    """Its best program so far."""
    seeds: tuple[int, ...]
    """The training seeds (validation counterexamples included)."""
    stats: SearchStats
    """The leaf search's cumulative statistics."""
    seeds_solved: int = 0
    """Training seeds the search has got past (all of them when solved)."""


class LeafSearches(Protocol):
    def simulate(self, requests: list[tuple[tuple, int]], cut: Callable[[], bool] | None = None) -> list[LeafReport]:
        """Run (or resume) PBR_Prog on each ``(leaf, candidates)``; reports in order.
        When ``cut()`` holds (time is up, or a stop was asked for), the searches end
        early and report where they are (status ``interrupted``)."""

    def close(self) -> None: ...


NO_REWARD = -1.0
"""q of a leaf whose search has not yet ranked any program (the lowest Karel reward)."""


LOW_LEVEL = ("prog", "enumr")
"""The leaf searches PBR_Sket can drive: PBR_Prog (PBR) or EnumR (PBR_Sket+EnumR)."""


def leaf_search(domain: Domain, leaf: tuple, config: SearchConfig, low: str):
    """A fresh low-level search on ``leaf``: PBR_Prog, or EnumR with no new loops."""
    if low == "prog":
        return PBRProg(domain, to_program(leaf), config)
    if low == "enumr":
        return EnumR(domain, to_program(leaf), config, loops=False)
    raise ValueError(f"unknown low-level search {low!r}; have {', '.join(LOW_LEVEL)}")


def leaf_quality(search, result) -> float:
    """q: the mean reward the leaf's best program actually gets on the training seeds.

    For a solved leaf that is its EVAL; otherwise the program's literal runs (stopping
    at holes), not EVAL's optimistic score of a fresh conditional, which can reach the
    threshold on every seed with no program that does (seen on DoorKey), and would
    then draw the whole tree to that leaf.
    """
    if result.status == Status.SOLVED:
        return result.train_reward
    if result.train_reward == float("-inf"):
        return NO_REWARD
    rewards = search.per_seed(result.program)
    return sum(rewards) / len(rewards)


def simulate_leaf(searches: dict, domain: Domain, config: SearchConfig, low: str, leaf: tuple, candidates: int,
                  cut: Callable[[], bool] | None = None) -> LeafReport:
    """One simulation: create or resume the leaf's search for ``candidates`` more candidates
    (ended early, ``interrupted``, when ``cut()`` holds)."""
    search = searches.get(leaf)
    if search is None:
        search = searches[leaf] = leaf_search(domain, leaf, config, low)
    result = search.run(max_candidates=candidates, should_stop=cut)
    return _report(leaf, search, result)


def _report(leaf: tuple, search, result) -> LeafReport:
    return LeafReport(leaf, leaf_quality(search, result), result.status, result.program, tuple(search.seeds),
                      dataclasses.replace(result.stats), result.seeds_solved)


class LeafWorker:
    """One worker's leaf searches, which it runs ahead and copies while it waits.

    A round of PBR_Sket waits for its slowest leaf, and a leaf's search lived in one
    worker, so a worker often had nothing to do (MiniGrid's key step, 2 workers: 1.08
    cores busy, and 60 of 105 rounds sent both leaves to the same worker).  So a worker
    hears of every simulation the tree asks for (:meth:`note`), and while it waits it
    runs, most-asked leaf first, each leaf up to one simulation past the tree's count:
    ahead on its own leaves, and as a copy of another worker's leaf, replayed from the
    start (a search is deterministic for its candidate budgets, so the copy is the same
    search).  The pool then sends a request to whichever worker is furthest along.

    Work done while waiting stops between two queue entries when a message arrives, and
    resumes later with the rest of its candidate budget: that is exactly the run that
    was not stopped, so every report is the one :func:`simulate_leaf` gives.
    """

    def __init__(self, domain: Domain, config: SearchConfig, low: str, cut: Callable[[], bool] | None = None):
        self.domain, self.config, self.low = domain, config, low
        self.cut = cut
        """Whether the run is being stopped: requests are then answered at once, with
        where their searches are (status ``interrupted``)."""
        self.cut_report: LeafReport | None = None
        self.searches: dict[tuple, object] = {}
        self.done: dict[tuple, int] = {}
        """Simulations this worker's search of the leaf has finished."""
        self.reports: dict[tuple, dict[int, LeafReport]] = {}
        """Reports of finished simulations the tree has not asked for yet, by number."""
        self.asked: dict[tuple, tuple[int, int]] = {}
        """(simulations the tree has asked for, candidates per simulation), per leaf."""
        self.partial: dict[tuple, int] = {}
        """The candidate count a simulation stopped by a message ends at."""
        self.finished: set[tuple] = set()
        """Leaves whose search is solved or exhausted."""

    def note(self, leaf: tuple, candidates: int, k: int) -> None:
        """The tree has asked for the leaf's ``k``-th simulation (of ``candidates``)."""
        if k > self.asked.get(leaf, (0, 0))[0]:
            self.asked[leaf] = (k, candidates)
        reports = self.reports.get(leaf)
        if reports:
            for i in [i for i in reports if i <= k]:
                del reports[i]

    def request(self, leaf: tuple, candidates: int, k: int) -> LeafReport:
        """The report of the leaf's ``k``-th simulation of ``candidates`` candidates."""
        report = self.reports.get(leaf, {}).get(k)
        if report is None and self.done.get(leaf, 0) >= k:
            raise RuntimeError(f"simulation {k} of a leaf was asked for after a later one")
        while report is None:
            report = self._simulate(leaf, candidates, self.cut)
            if report is None and self.cut_report is not None:
                return self.cut_report
            if self.done[leaf] != k:
                report = None
        self.note(leaf, candidates, k)
        return report

    def progress(self) -> dict[tuple, int]:
        return dict(self.done)

    def think_ahead(self, should_stop: Callable[[], bool]) -> bool:
        """Run one simulation while waiting (until ``should_stop``); False when none is left."""
        todo = [leaf for leaf, (k, _) in self.asked.items()
                if leaf not in self.finished and self.done.get(leaf, 0) <= k]
        if not todo:
            return False
        leaf = max(todo, key=lambda x: (self.asked[x][0], -self.done.get(x, 0)))
        self._simulate(leaf, self.asked[leaf][1], should_stop)
        return True

    def _simulate(self, leaf: tuple, candidates: int, should_stop: Callable[[], bool] | None = None) -> LeafReport | None:
        """The search's next simulation (None if ``should_stop`` stopped it first)."""
        search = self.searches.get(leaf)
        if search is None:
            search = self.searches[leaf] = leaf_search(self.domain, leaf, self.config, self.low)
            self.done[leaf] = 0
        end = self.partial.pop(leaf, search.stats.candidates + candidates)
        result = search.run(max_candidates=end - search.stats.candidates, should_stop=should_stop)
        if result.status == Status.INTERRUPTED:
            self.partial[leaf] = end
            if self.cut is not None and self.cut():
                self.cut_report = _report(leaf, search, result)
            return None
        self.done[leaf] += 1
        report = _report(leaf, search, result)
        if self.done[leaf] > self.asked.get(leaf, (0, 0))[0]:  # a replayed one is never asked for
            self.reports.setdefault(leaf, {})[self.done[leaf]] = report
        if result.status != Status.BUDGET:
            self.finished.add(leaf)
        return report


class SerialLeaves:
    """All leaf searches in this process, one after another."""

    def __init__(self, env: str, env_args: dict, config: SearchConfig, low: str = "prog", domain: Domain | None = None):
        self.domain = domain if domain is not None else make(env, **env_args)
        self.config = config
        self.low = low
        self.searches: dict[tuple, object] = {}

    def simulate(self, requests: list[tuple[tuple, int]], cut: Callable[[], bool] | None = None) -> list[LeafReport]:
        return [simulate_leaf(self.searches, self.domain, self.config, self.low, leaf, n, cut) for leaf, n in requests]

    def close(self) -> None:
        self.searches.clear()
