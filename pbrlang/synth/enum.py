"""The enumerative baselines of §5.1: EnumS and EnumR (and, on a sketch, Sket+EnumR).

Both enumerate the whole DSL top-down, with no lazy conditionals and no
annotations; a ``??C`` hole expands by

    ??C ::= skip | c; ??C | if b { ??C }; ??C | if b { ??C } else { ??C }; ??C | while b { ??C }; ??C

(``while`` only where loops are allowed: not when completing a loop sketch).

* :class:`EnumS` runs *complete* programs in order of increasing structural cost.
* :class:`EnumR` runs *partial* programs (a run stops at the first hole) and expands
  the best by ``reward - lambda * COST``, at the hole the run stopped at.

They share PBR_Prog's execution (:func:`~pbrlang.synth.rules.run_plain`), training
seeds, non-termination penalty, candidate counting and budgets, so the tables
compare like with like.  Both are resumable: :meth:`run` continues where it stopped.
"""

from __future__ import annotations

import heapq
import itertools
import time
from typing import Callable, Iterator

from pbrlang.domains.base import Domain
from pbrlang.gcpause import paused_gc
from pbrlang.synth.complete import ProgResult, SearchConfig, SearchStats, queue_priority, skill_table
from pbrlang.synth.loop import Limits, Progress, Status
from pbrlang.synth.program import Act, Hole, If, Program, While, cost, finalize, literals, replace_hole
from pbrlang.synth.rules import run_plain


class _Enumerator:
    """What EnumS and EnumR share: the action/condition alphabet, EVAL, budgets."""

    def __init__(self, domain: Domain, config: SearchConfig, loops: bool):
        self.domain = domain
        self.config = config
        self.budget = config.budget.resolve(domain.horizon)
        self.skills = skill_table(domain, config)
        self.alpha = domain.abstraction()
        self.cycles = domain.cycle_keys() if config.skip_cycles else None
        self.conditions = literals(config.predicate_mask)
        self.loops = loops
        self.seeds: list[int] = list(config.train_seeds)
        self.stats = SearchStats()
        self.best: Program | None = None
        self.best_reward = float("-inf")
        self.solved = False
        self.queue: list = []
        self.i = 0
        """Training seeds the best program solves (for the progress display)."""

    def episodes(self, program: Program):
        """Plain runs on the training seeds: (reward with penalty, hole reached or None)."""
        out = []
        for seed in self.seeds:
            red = run_plain(program, self.domain.reset(seed), self.skills, self.alpha, self.config.predicate_mask,
                            self.budget.horizon, self.budget.fuel, cycles=self.cycles, budget=self.budget)
            self.stats.steps += red.steps
            self.stats.evaluations += 1
            r = red.reward - (self.config.penalty if red.status.is_budget else 0.0)
            out.append((r, red.hole))
        return out

    def per_seed(self, program: Program) -> list[float]:
        return [r for r, _ in self.episodes(program)]

    def consider(self, program: Program, rewards: list[float]) -> None:
        """Keep the best program; solved when every training seed reaches the threshold."""
        mean = sum(rewards) / len(rewards)
        if mean > self.best_reward:
            self.best, self.best_reward = program, mean
            self.i = sum(r >= self.config.threshold - 1e-9 for r in rewards)
        if all(r >= self.config.threshold - 1e-9 for r in rewards):
            self.best, self.best_reward, self.solved = program, mean, True

    def statements(self, hole: int, next_hole: int) -> Iterator[tuple[tuple, int]]:
        """The productions ``??C ::= ...`` for hole ``hole``: (replacement, new next_hole)."""
        yield (), next_hole
        for name, args in self.config.actions:
            yield (Act(name, args), Hole(hole)), next_hole
        for b in self.conditions:
            yield (If(b, (Hole(next_hole),)), Hole(hole)), next_hole + 1
        for b in self.conditions:
            yield (If(b, (Hole(next_hole),), (Hole(next_hole + 1),)), Hole(hole)), next_hole + 2
        if self.loops:
            for b in self.conditions:
                yield (While(b, (Hole(next_hole),)), Hole(hole)), next_hole + 1

    def result(self, status: Status) -> ProgResult:
        best = self.best if self.best is not None else Program((), 0)
        return ProgResult(status, Program(finalize(best.body), best.next_hole), self.best_reward, self.i, self.stats)


class EnumR(_Enumerator):
    """EnumR: best-first over partial programs by ``reward - lambda * COST``."""

    def __init__(self, domain: Domain, start: Program, config: SearchConfig, loops: bool = True):
        super().__init__(domain, config, loops)
        self._tiebreak = itertools.count()
        self.start = start
        self.started = False

    def push(self, program: Program) -> None:
        self.stats.candidates += 1
        runs = self.episodes(program)
        rewards = [r for r, _ in runs]
        holes = [h for _, h in runs if h is not None]
        if not holes:  # complete on every training seed
            self.consider(program, rewards)
            if not self.solved:
                self.stats.dead += 1
            return
        mean = sum(rewards) / len(rewards)
        if mean > self.best_reward:
            self.best, self.best_reward = program, mean
        priority = queue_priority(mean, cost(program.body), self.config)
        heapq.heappush(self.queue, (-priority, next(self._tiebreak), program, holes[0]))
        self.stats.queue_max = max(self.stats.queue_max, len(self.queue))

    def run(self, time_budget=None, max_candidates=None, progress: Callable | None = None, should_stop=None) -> ProgResult:
        with paused_gc():
            return self._run(time_budget, max_candidates, progress, should_stop)

    def _run(self, time_budget, max_candidates, progress, should_stop) -> ProgResult:
        start = time.perf_counter()
        limits = Limits(time_budget, max_candidates, should_stop, self.stats.candidates)
        report = Progress(progress)
        status = Status.EXHAUSTED
        if not self.started:
            self.started = True
            self.push(self.start)
        while not self.solved and self.queue:
            stop = limits.reached(self.stats.candidates)
            if stop is not None:
                status = stop
                break
            _, _, program, hole = heapq.heappop(self.queue)
            for new, nxt in self.statements(hole, program.next_hole):
                self.push(Program(replace_hole(program.body, hole, new), nxt))
                if self.solved:
                    break
            report.tick(self)
        self.stats.elapsed += time.perf_counter() - start
        report.done(self)
        return self.result(Status.SOLVED if self.solved else status)


class EnumS(_Enumerator):
    """EnumS: every complete program, in order of increasing structural cost."""

    def __init__(self, domain: Domain, config: SearchConfig, max_cost: int = 64):
        super().__init__(domain, config, loops=True)
        self.actions = tuple(Act(n, a) for n, a in config.actions)
        self._programs = (p for k in range(1, max_cost + 1) for p in self.of_cost(k))
        self.level = 0

    def of_cost(self, k: int) -> Iterator[tuple]:
        """Statement sequences of cost exactly ``k`` (bodies are non-empty)."""
        self.level = k
        return self._seqs(k)

    def _seqs(self, k: int) -> Iterator[tuple]:
        if k == 0:
            yield ()
            return
        for first, c in self._stmts(k):
            for rest in self._seqs(k - c):
                yield (first,) + rest

    def _stmts(self, k: int) -> Iterator[tuple[object, int]]:
        """Single statements of cost at most ``k``, with their cost."""
        for a in self.actions:
            yield a, 1
        for j in range(1, k):  # if / while with a body of cost j
            for b in self.conditions:
                for body in self._seqs(j):
                    yield If(b, body), 1 + j
            for b in self.conditions:
                for body in self._seqs(j):
                    yield While(b, body), 1 + j
            for j1 in range(1, j):
                for b in self.conditions:
                    for then in self._seqs(j1):
                        for orelse in self._seqs(j - j1):
                            yield If(b, then, orelse), 1 + j

    def run(self, time_budget=None, max_candidates=None, progress: Callable | None = None, should_stop=None) -> ProgResult:
        with paused_gc():
            return self._run(time_budget, max_candidates, progress, should_stop)

    def _run(self, time_budget, max_candidates, progress, should_stop) -> ProgResult:
        start = time.perf_counter()
        limits = Limits(time_budget, max_candidates, should_stop, self.stats.candidates)
        report = Progress(progress)
        status = Status.EXHAUSTED
        while not self.solved:
            stop = limits.reached(self.stats.candidates)
            if stop is not None:
                status = stop
                break
            body = next(self._programs, None)
            if body is None:
                break
            self.stats.candidates += 1
            program = Program(body, 0)
            self.consider(program, [r for r, _ in self.episodes(program)])
            report.tick(self)
        self.stats.elapsed += time.perf_counter() - start
        report.done(self)
        return self.result(Status.SOLVED if self.solved else status)
