"""EnumS+PBR_Prog (§5.1): loop sketches by increasing cost instead of MCTS.

The ablation keeps PBR_Prog as the low level but replaces PBR_Sket's guidance
by plain enumeration: round ``r`` gives every leaf sketch of cost at most ``r``
(eq. 5, in cost order) ``sim_candidates`` more PBR_Prog candidates, resuming
its queue, so the budget spreads evenly and the search is complete in the limit.
"""

from __future__ import annotations

import time
from typing import Callable

from pbrlang.domains.base import Domain
from pbrlang.synth.complete import ProgResult, SearchConfig, SearchStats
from pbrlang.synth.leaves import LeafReport, simulate_leaf
from pbrlang.synth.loop import Limits, Progress, Status
from pbrlang.synth.mcts import SketConfig
from pbrlang.synth.program import Program
from pbrlang.synth.sketch import enumerate_by_cost, loops, to_text


class EnumSketches:
    def __init__(self, domain: Domain, config: SearchConfig, sket: SketConfig):
        self.domain, self.config, self.sket = domain, config, sket
        self.sketches = list(enumerate_by_cost(sket.conditions, sket.max_loops, sket.leading_hole))
        self.searches: dict = {}
        self.reports: dict[tuple, LeafReport] = {}
        self.best: LeafReport | None = None
        self.round = 0
        self.position = 0
        self.stats = SearchStats()
        self.seeds = list(config.train_seeds)
        self.i = 0

    @property
    def best_reward(self) -> float:
        return self.best.quality if self.best is not None else float("-inf")

    @property
    def queue(self) -> list:
        return self.sketches

    def _next(self) -> tuple | None:
        """The next sketch of the current round (None once every sketch is exhausted)."""
        while True:
            if self.position >= len(self.sketches) or loops(self.sketches[self.position]) > self.round:
                if len(self.reports) == len(self.sketches) and all(r.status == Status.EXHAUSTED for r in self.reports.values()):
                    return None
                self.round += 1
                self.position = 0
            sk = self.sketches[self.position]
            self.position += 1
            if loops(sk) <= self.round and (sk not in self.reports or self.reports[sk].status != Status.EXHAUSTED):
                return sk

    def run(self, time_budget=None, max_candidates=None, progress: Callable | None = None, should_stop=None) -> ProgResult:
        start = time.perf_counter()
        limits = Limits(time_budget, max_candidates, should_stop)
        report = Progress(progress, interval=0.0)
        status = Status.BUDGET
        while True:
            stop = limits.reached(self.stats.candidates)
            if stop is not None:
                status = stop
                break
            leaf = self._next()
            if leaf is None:
                status = Status.EXHAUSTED
                break
            before = self.reports.get(leaf)
            rep = simulate_leaf(self.searches, self.domain, self.config, "prog", leaf, self.sket.sim_candidates,
                                limits.cut)
            for k in ("candidates", "evaluations", "steps"):
                setattr(self.stats, k, getattr(self.stats, k) + getattr(rep.stats, k) - (getattr(before.stats, k) if before else 0))
            self.reports[leaf] = rep
            if self.best is None or rep.status == Status.SOLVED or rep.quality > self.best.quality:
                self.best = rep
            report.tick(self)
            if rep.status == Status.SOLVED:
                status = Status.SOLVED
                break
        self.stats.elapsed += time.perf_counter() - start
        report.done(self)
        if self.best is None:
            return ProgResult(status, Program((), 0), float("-inf"), 0, self.stats)
        self.seeds = list(self.best.seeds)
        self.i = len(self.seeds) if status == Status.SOLVED else 0
        return ProgResult(status, self.best.program, self.best.quality, self.i, self.stats)

    def record(self) -> dict:
        names = [f"{n}({', '.join(a)})" for n, a in self.domain.signature.ground_predicates()]
        return {
            "sketch_found": to_text(self.best.leaf, names) if self.best else None,
            "sketches_tried": len(self.reports),
            "rounds": self.round,
        }
