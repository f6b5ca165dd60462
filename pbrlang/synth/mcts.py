"""PBR_Sket (§4.2, Appendix D): Monte Carlo tree search over loop sketches.

Each iteration does the paper's four steps:

* **Selection** — from the root, follow the child with the greatest
  ``UCT_u = R_u + 2 C_p sqrt(2 ln N / N_u)`` until a node that still has an
  untried production for its leftmost ``??S``, or a leaf sketch;
* **Expansion** — apply the next untried production (``??S ::= ??C`` or
  ``??S ::= ??C; while b { ??S }; ??S``) to that leftmost ``??S``;
* **Simulation** — Appendix D's heuristic: the new node's remaining ``??S``
  become ``??C`` (the nearest leaf), and ``q = PBR_Prog(e, leaf, Q, xi)`` with a
  budget of ``sim_candidates``; a leaf sampled again resumes its own queue Q;
* **Backpropagation** — ``q`` is averaged into every node on the path (or, with
  ``backup = "max"``, an extension, the best ``q`` is kept).

The search stops when a leaf yields a program at the threshold, or at the budget.
Simulations run in rounds of ``batch`` iterations (a *virtual loss* keeps a
round's selections apart), so a process pool can run a round's leaves at once;
the round size is a setting, not the worker count, so any number of workers
gives the same result for a seed.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

from pbrlang.synth.leaves import LeafReport, LeafSearches
from pbrlang.synth.loop import Limits, Progress, Status
from pbrlang.synth.sketch import ROOT, Production, expand, is_leaf, nearest_leaf, productions


@dataclass
class SketConfig:
    """The knobs of PBR_Sket."""

    conditions: tuple[tuple[int, bool], ...]
    """Loop conditions ``b`` (literals over the task's predicates)."""
    cp: float = 0.5
    """C_p, the UCT exploration constant."""
    sim_candidates: int = 200
    """PBR_Prog candidates per simulation (resumed leaves get this much more)."""
    max_loops: int = 3
    """Loops a sketch may have (deeper expansions use only ``??S ::= ??C``)."""
    nested: bool = True
    """Whether a loop may open inside another's body (off: sketches are sequences of loops)."""
    batch: int = 1
    """Iterations per round (run in parallel by a pool)."""
    leading_hole: bool = False
    """Eq. 5's ``??C`` before each loop (see :func:`~pbrlang.synth.sketch.expand`)."""
    widening: float = 0.0
    """Progressive widening (an extension): a node with N visits has at most
    ``ceil(N ** widening)`` children, so selection goes back to the good ones before
    every production is tried; 0 expands all of a node's children first (§4.2)."""
    backup: str = "mean"
    """What UCT's R_u is: ``mean``, the average q of the simulations through u (§4.2),
    or ``max`` (an extension), the best q under u, so one promising leaf is not
    averaged away by its siblings where rewards are sparse (docs/synthesis.md)."""
    start_states: tuple[int, ...] = ()
    """alpha of each training start, to leave out opening loops that never run (an
    extension; empty: every condition, as in §4.2; see :func:`~pbrlang.synth.sketch.productions`)."""
    stall: float = 1.0
    """Stall discount gamma (an extension; 1 = off, as in §4.2): a simulation that
    leaves its leaf's q where it was backs up ``q * gamma**k``, k the simulations in
    a row that have not raised it, so a resumed search stuck at a high q yields its
    visits to leaves that still improve (docs/synthesis.md)."""


class Node:
    """A search-tree node: a sketch, its visit count N_u and reward sum."""

    __slots__ = ("sketch", "parent", "children", "untried", "visits", "total", "best", "virtual", "dead")

    def __init__(self, sketch: tuple, parent: "Node | None", config: SketConfig):
        self.sketch = sketch
        self.parent = parent
        self.children: list[Node] = []
        self.untried: list[Production] = [] if is_leaf(sketch) else list(
            productions(config.conditions, sketch, config.max_loops, config.start_states, config.nested))
        self.visits = 0
        self.total = 0.0
        self.best = -math.inf
        """The best q of a simulation through this node (R_u with ``backup = "max"``)."""
        self.virtual = 0
        self.dead = False
        """No simulation under this node can improve any more (exhausted leaf searches)."""

    def uct(self, parent_visits: int, cp: float, backup: str = "mean") -> float:
        n = self.visits + self.virtual
        if n == 0:
            return math.inf
        if backup == "mean":
            r = self.total / n  # a virtual visit counts as reward 0
        else:
            r = self.best if self.visits else 0.0  # so does a node with only virtual visits
        return r + 2 * cp * math.sqrt(2 * math.log(max(parent_visits, 1)) / n)

    def size(self) -> int:
        return 1 + sum(c.size() for c in self.children)


@dataclass
class SketStats:
    iterations: int = 0
    rounds: int = 0
    leaves: int = 0
    """Distinct leaf sketches PBR_Prog has searched."""
    candidates: int = 0
    evaluations: int = 0
    steps: int = 0
    elapsed: float = 0.0


@dataclass
class SketResult:
    status: Status
    """``solved``, ``budget``, ``exhausted`` (every leaf search ended) or ``interrupted``."""
    best: LeafReport | None
    """The leaf whose program has the best reward (the solving one when solved)."""
    tree_size: int
    stats: SketStats = field(default_factory=SketStats)


class PBRSket:
    """The MCTS over loop sketches; leaf searches live in ``leaves``."""

    def __init__(self, leaves: LeafSearches, config: SketConfig):
        self.leaves = leaves
        self.config = config
        self.root = Node(ROOT, None, config)
        self.stats = SketStats()
        self.best: LeafReport | None = None
        self.reports: dict[tuple, LeafReport] = {}
        self.dead_leaves: set[tuple] = set()
        self.stalled: dict[tuple, int] = {}
        """Per leaf: the simulations in a row that have not raised its q."""

    @property
    def best_reward(self) -> float:
        """The best leaf's q so far (-inf before the first simulation)."""
        return self.best.quality if self.best is not None else -math.inf

    # -- the four steps -----------------------------------------------------------------
    def _widen(self, node: Node) -> bool:
        """Whether ``node`` may get a new child now."""
        if not node.untried:
            return False
        if self.config.widening <= 0 or not node.children:
            return True
        return len(node.children) < math.ceil((node.visits + node.virtual) ** self.config.widening)

    def select(self) -> Node:
        node = self.root
        while not self._widen(node) and node.children:
            live = [c for c in node.children if not c.dead]
            if not live:
                break
            n = node.visits + node.virtual
            node = max(live, key=lambda c: c.uct(n, self.config.cp, self.config.backup))
        return node

    def expand(self, node: Node) -> Node:
        if not node.untried or (not self._widen(node) and any(not c.dead for c in node.children)):
            return node  # a leaf sketch: simulate it again (its search resumes)
        child = Node(expand(node.sketch, node.untried.pop(0), self.config.leading_hole), node, self.config)
        node.children.append(child)
        return child

    def backpropagate(self, node: Node, q: float, dead: bool) -> None:
        if dead and not node.untried and not node.children:
            node.dead = True
        while node is not None:
            node.visits += 1
            node.total += q
            node.best = max(node.best, q)
            node.virtual -= 1
            if node.children and not node.untried and all(c.dead for c in node.children):
                node.dead = True
            node = node.parent

    # -- rounds --------------------------------------------------------------------------
    def round(self, cut: Callable[[], bool] | None = None) -> bool:
        """One round of ``batch`` iterations; True when a leaf solved the task.  When
        ``cut()`` holds, the leaf searches end early (and the run after this round)."""
        picked: list[tuple[Node, tuple]] = []
        for _ in range(self.config.batch):
            node = self.select()
            if node.dead:
                break
            node = self.expand(node)
            leaf = nearest_leaf(node.sketch)
            picked.append((node, leaf))
            walk = node
            while walk is not None:  # virtual loss until the round's results are in
                walk.virtual += 1
                walk = walk.parent
        if not picked:
            return False
        requests = list(dict.fromkeys(leaf for _, leaf in picked if leaf not in self.dead_leaves))
        for report in self.leaves.simulate([(leaf, self.config.sim_candidates) for leaf in requests], cut):
            self._record(report)
        solved = False
        for node, leaf in picked:
            report = self.reports[leaf]
            self.stats.iterations += 1
            self.backpropagate(node, self._discounted(report), leaf in self.dead_leaves)
            solved |= report.status == Status.SOLVED
        self.stats.rounds += 1
        return solved

    def _discounted(self, report: LeafReport) -> float:
        """The q a simulation backs up: discounted while its leaf's search is stalled."""
        q = report.quality
        k = self.stalled.get(report.leaf, 0)
        return q * self.config.stall ** k if q > 0 else q

    def _record(self, report: LeafReport) -> None:
        before = self.reports.get(report.leaf)
        if before is not None and report.quality <= before.quality:
            self.stalled[report.leaf] = self.stalled.get(report.leaf, 0) + 1
        else:
            self.stalled[report.leaf] = 0
        if before is None:
            self.stats.leaves += 1
        else:
            self.stats.candidates -= before.stats.candidates
            self.stats.evaluations -= before.stats.evaluations
            self.stats.steps -= before.stats.steps
        self.stats.candidates += report.stats.candidates
        self.stats.evaluations += report.stats.evaluations
        self.stats.steps += report.stats.steps
        self.reports[report.leaf] = report
        if report.status == Status.EXHAUSTED:
            self.dead_leaves.add(report.leaf)
        if report.status == Status.SOLVED and (self.best is None or self.best.status != Status.SOLVED):
            self.best = report
        elif self.best is None or (self.best.status != Status.SOLVED and report.quality > self.best.quality):
            self.best = report

    def run(
        self,
        time_budget: float | None = None,
        max_candidates: int | None = None,
        progress: Callable[["PBRSket"], None] | None = None,
        should_stop: Callable[[], bool] | None = None,
    ) -> SketResult:
        start = time.perf_counter()
        limits = Limits(time_budget, max_candidates, should_stop)
        report = Progress(progress, interval=0.0)
        inner = Progress(progress, interval=1.0)  # a round of large leaf searches can take minutes

        def cut() -> bool:
            inner.tick(self)  # the counts as of the last round, and the time now
            return limits.cut()

        status = Status.BUDGET
        while True:
            if self.root.dead:
                status = Status.EXHAUSTED
                break
            stop = limits.reached(self.stats.candidates)
            if stop is not None:
                status = stop
                break
            if self.round(cut):
                status = Status.SOLVED
                break
            report.tick(self)
        self.stats.elapsed += time.perf_counter() - start
        report.done(self)
        return SketResult(status, self.best, self.root.size(), self.stats)
