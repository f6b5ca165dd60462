"""PBR_Prog searches on leaf sketches, kept alive between MCTS visits.

PBR_Sket measures a leaf sketch by ``q = PBR_Prog(e, leaf, Q, xi)`` and, when it
samples the leaf again, resumes the leaf's own queue Q (§4.2).  A
:class:`LeafSearches` owns those searches: :class:`SerialLeaves` in this process,
:class:`~pbrlang.synth.parallel.PoolLeaves` spread over worker processes.  Each
search is deterministic for its candidate budgets, so both give the same results.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Protocol

from pbrlang.domains.base import Domain, make
from pbrlang.synth.complete import PBRProg, SearchConfig, SearchStats
from pbrlang.synth.enum import EnumR
from pbrlang.synth.program import Program
from pbrlang.synth.sketch import to_program


@dataclass
class LeafReport:
    """What one simulation (a PBR_Prog run on a leaf) reports back to the tree."""

    leaf: tuple
    quality: float
    """q(e, leaf): the best EVAL reward PBR_Prog has reached on the leaf so far."""
    status: str
    """The PBR_Prog status: solved, budget or exhausted."""
    program: Program
    """Its best program so far."""
    seeds: tuple[int, ...]
    """The training seeds (validation counterexamples included)."""
    stats: SearchStats
    """The leaf search's cumulative statistics."""
    seeds_solved: int = 0
    """Training seeds the search has got past (all of them when solved)."""


class LeafSearches(Protocol):
    def simulate(self, requests: list[tuple[tuple, int]]) -> list[LeafReport]:
        """Run (or resume) PBR_Prog on each ``(leaf, candidates)``; reports in order."""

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
    if result.status == "solved":
        return result.train_reward
    if result.train_reward == float("-inf"):
        return NO_REWARD
    rewards = search.per_seed(result.program)
    return sum(rewards) / len(rewards)


def simulate_leaf(searches: dict, domain: Domain, config: SearchConfig, low: str, leaf: tuple, candidates: int) -> LeafReport:
    """One simulation: create or resume the leaf's search for ``candidates`` more candidates."""
    search = searches.get(leaf)
    if search is None:
        search = searches[leaf] = leaf_search(domain, leaf, config, low)
    result = search.run(max_candidates=candidates)
    quality = leaf_quality(search, result)
    return LeafReport(leaf, quality, result.status, result.program, tuple(search.seeds), dataclasses.replace(result.stats),
                      result.seeds_solved)


class SerialLeaves:
    """All leaf searches in this process, one after another."""

    def __init__(self, env: str, env_args: dict, config: SearchConfig, low: str = "prog", domain: Domain | None = None):
        self.domain = domain if domain is not None else make(env, **env_args)
        self.config = config
        self.low = low
        self.searches: dict[tuple, object] = {}

    def simulate(self, requests: list[tuple[tuple, int]]) -> list[LeafReport]:
        return [simulate_leaf(self.searches, self.domain, self.config, self.low, leaf, n) for leaf, n in requests]

    def close(self) -> None:
        self.searches.clear()
