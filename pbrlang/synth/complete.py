"""Algorithm 1 (PBR_Prog): reward-guided completion of a loop sketch.

A priority queue ``Q`` of partial programs, ordered by ``reward - lambda * COST``
(reward averaged over the N training seeds, EVAL), is expanded at the
nonterminal each program reached when it was executed (REDUCE) on its seed.
A complete program that reaches the threshold xi on seed i moves the search on
to seed i + 1 (progression).  Search state persists in the object, so a search
can be resumed with more budget — PBR_Sket (MCTS) resumes a leaf's queue.

Where the printed pseudo-code is ambiguous, this module does the evident intent,
and says so: line 10 keeps the *better* program; a program that already solves
the next seed moves on at once; and when all N seeds are passed, the program is
re-checked on all of them (a later conditional could in principle break an
earlier seed) and the search goes back to the first seed that fails.
"""

from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import dataclass, field
from typing import Callable

from pbrlang.domains.base import Domain, make
from pbrlang.gcpause import paused_gc
from pbrlang.runtime.outcome import Budget
from pbrlang.synth.loop import Limits, Progress, Status
from pbrlang.synth.program import (
    Act, Hole, If, Program, Skip, While, chain_at, cost, find_pending_options, hole_path, plain_equal_outside,
    replace_hole,
)
from pbrlang.synth.rules import Reduced, reduce, resume_plain, run_plain


@dataclass
class SearchConfig:
    """The knobs of PBR_Prog (normally filled from a task file)."""

    actions: tuple[tuple[str, tuple[str, ...]], ...]
    """Ground actions the synthesizer may enumerate; ``("return", ())`` for return."""
    predicate_mask: int
    """Bits of alpha(sigma) (ground predicates) the abstraction and conditions use."""
    train_seeds: tuple[int, ...]
    validation_seeds: tuple[int, ...] = ()
    """Checked once all training seeds pass; the first that fails joins the training
    seeds and the search goes on (an extension: the paper stops at N seeds)."""
    procedures: tuple = ()
    """``(name, ProcedureSkill)`` pairs: library procedures offered as actions (§4.3)."""
    validation_env_args: tuple[tuple[str, object], ...] = ()
    """Env args that differ for the validation worlds (e.g. ``(("size", 12),)``: check
    programs on larger worlds than they are trained on)."""
    validation_envs: tuple[str, ...] = ()
    """Other domain ids whose worlds from ``validation_seeds`` are checked after the
    task's own (the same signature: e.g. a procedure's other layouts)."""
    threshold: float = 1.0
    lam: float = 0.04
    cost_only: bool = False
    """Priority by structural cost alone (the "cost only" row of Table 7)."""
    penalty: float = 0.1
    """Subtracted from the reward of a run that ends by a budget (does not terminate)."""
    budget: Budget = Budget()
    eval_scope: str = "all"
    resume_eval: bool = True
    """EVAL a child from where its parent's run on each seed stopped, when only the
    expanded hole differs (exact: see :class:`ParentRuns`); off re-runs every seed."""
    monotone: bool = True
    """Line 16 moves on to seed i + 1 only with a program whose EVAL is at least that of
    the program the search last moved on with (an extension: the paper moves on with any
    program that solves seed i, so a stale queue entry that solves an old seed can throw
    away the progress made since; see docs/synthesis.md)."""
    close_solved: bool = True
    """A hole that execution reaches once its seed's reward already meets xi is closed
    with ``skip`` (nothing else there can be justified by this seed; later seeds widen the
    program where they need to).  Off, the search also enqueues every action sequence
    after the solved point, which all EVAL the same and flood the queue."""
    prune_noops: bool = True
    """ACTION-NOOP (an extension): prune a candidate whose newly enumerated action leaves
    the world and the reward as they were, e.g. ``pickUp(key)`` facing no key or ``move()``
    into a wall (needs the domain's exact state key, :meth:`Domain.cycle_keys`)."""
    noop_keeps_merges: bool = True
    """ACTION-NOOP spares an action that IF-MERGE may merge into the statements after its
    pending conditional (see :meth:`~pbrlang.synth.rules.Reducer.action`); off prunes it
    too, as before 2026-12-16 (the MiniGrid task files: their key step was faster so)."""
    return_merge: bool = False
    """Where closing a solved hole with ``skip`` ends in IF-MERGE-FAIL, the branch
    rejoins at the first ``return`` after its pending conditional instead (an
    extension, :func:`~pbrlang.synth.rules.return_join`): the step is done there, and
    ``if (b) {S1'} else {S2'}; return`` ends it on both paths.  Off: pruned, as in §4.1."""
    plain_pass: bool = False
    """Lines 4-7 also move on when REDUCE adds a conditional (ACTION-LAZYBRANCH) but the
    best program's plain run (Fig. 8) already solves the seed (an extension): the new
    state was off the inferred preconditions, yet nothing needs to change there.  Most
    useful before library calls, whose inferred preconditions are the few states the
    earlier seeds called them in, while the procedure works from many more."""
    skip_cycles: bool = True
    """Skip the rounds of a loop that has come back to an earlier state (exact: see
    :class:`~pbrlang.synth.rules.CycleWatch`); off runs every iteration."""


@dataclass
class SearchStats:
    candidates: int = 0
    """Programs executed by REDUCE after an expansion (Algorithm 1, line 15)."""
    evaluations: int = 0
    """Episodes run by EVAL."""
    steps: int = 0
    """Simulator steps (skill calls) over all executions."""
    pruned: int = 0
    duplicates: int = 0
    dead: int = 0
    """Complete programs that missed the threshold on their seed (not queued)."""
    queue_max: int = 0
    elapsed: float = 0.0


@dataclass
class Entry:
    program: Program
    hole: int | None
    reward: float
    seed_index: int
    progress: int = 0
    """Skill calls REDUCE executed on the entry's seed before it stopped."""


@dataclass
class ProgResult:
    status: Status
    """``solved`` (threshold on all N seeds), ``budget`` (time/candidates ran out),
    ``exhausted`` (queue empty) or ``interrupted``."""
    program: Program
    train_reward: float
    seeds_solved: int
    stats: SearchStats = field(default_factory=SearchStats)


def skill_table(domain: Domain, config: "SearchConfig") -> dict:
    """The functions for the task's actions: the domain's skills and the library procedures."""
    procedures = dict(config.procedures)
    names = {name for name, _ in config.actions}
    for proc in procedures.values():  # the skills the procedures call, too
        names |= {a.name for body in proc.bodies.values() for a in acts(body)}
    skills = {name: domain.skill(name) for name in names if name != "return" and name not in procedures}
    skills.update(procedures)
    return skills


def acts(stmts: tuple):
    """Every action in a block, nested ones included."""
    for s in stmts:
        t = type(s)
        if t is Act:
            yield s
        elif t is While:
            yield from acts(s.body)
        elif t is If:
            yield from acts(s.then)
            yield from acts(s.orelse)


def queue_priority(reward: float, structural_cost: float, config: SearchConfig) -> float:
    """Queue priority: reward - lambda * COST, or -COST with ``cost_only``."""
    return -structural_cost if config.cost_only else reward - config.lam * structural_cost



class ParentRuns:
    """The plain runs of a dequeued program on the training seeds, for its children's EVAL.

    A child differs from its parent at the expanded hole ``??h`` and, possibly,
    where REDUCE went on to rewrite it.  When the child agrees with the parent on
    every statement outside ``??h`` (checked: :func:`plain_equal_outside`), its run
    on a seed is the parent's run up to the first time that run reached ``??h``:
    so where the parent stopped at ``??h`` the child resumes from that state, and
    where the parent stopped elsewhere (or finished) the child's result is the
    parent's.  Otherwise the child is run from the initial state.  Either way EVAL
    gets exactly the reference numbers (tested against ``resume_eval = False``).
    """

    __slots__ = ("body", "hole", "path", "runs", "_program", "_chain")

    def __init__(self, program: Program, hole: int, runs: dict[int, Reduced]):
        self.body, self.hole, self.runs = program.body, hole, runs
        self.path = hole_path(program.body, hole)
        self._program = None
        self._chain = None

    def chain(self, program: Program) -> list | None:
        """Where ``program`` resumes (see :func:`chain_at`), or None if it does not agree."""
        if program is not self._program:
            self._program = program
            agrees = self.path is not None and plain_equal_outside(self.body, program.body, self.path)
            self._chain = chain_at(program.body, self.path) if agrees else None
        return self._chain


class PBRProg:
    """PBR_Prog on one sketch, resumable: call :meth:`run` again to continue."""

    def __init__(self, domain: Domain, sketch: Program, config: SearchConfig):
        self.domain = domain
        self.config = config
        self.budget = config.budget.resolve(domain.horizon)
        self.skills = skill_table(domain, config)
        self.alpha = domain.abstraction()
        keys = domain.cycle_keys()
        self.cycles = keys if config.skip_cycles else None
        self.noop_state = keys[1] if keys is not None and config.prune_noops else None
        self.mask = config.predicate_mask
        self.seeds: list[int] = list(config.train_seeds)
        self.seed_domains: list[tuple[Domain, Budget]] = [(domain, self.budget)] * len(self.seeds)
        own = domain
        if config.validation_env_args and domain.id:
            own = make(domain.id, **{**domain.env_args, **dict(config.validation_env_args)})
        self.validation_domains = [(d, config.budget.resolve(d.horizon))
                                   for d in (own, *(make(env) for env in config.validation_envs))]
        """The validation worlds' domains and budgets: the task's, then ``validation_envs``."""
        self.validation = [(seed, k) for k in range(len(self.validation_domains)) for seed in config.validation_seeds]
        """Validation seeds still to check, with the index of their domain."""
        self.passed: list[tuple[int, int]] = []
        """Validation seeds an earlier best program passed (see :meth:`_counterexample`)."""
        self.queue: list = []
        self._tiebreak = itertools.count()
        self.best = sketch
        self.best_reward = float("-inf")
        self.moved_on_reward = float("-inf")
        """EVAL of the program line 17 last moved on with (see ``monotone``)."""
        self.i = 0
        self.started = False
        self.solved = False
        self.stats = SearchStats()
        self._fresh_cache: list = [None, {}]
        self.seen: set = set()
        """Programs already queued: a program reached twice (e.g. by IF-ERASE from two
        parents) has the same future, so it is searched once."""

    # -- execution -------------------------------------------------------------------
    def _reward(self, red: Reduced) -> float:
        r = red.reward
        if red.status is not None and red.status.is_budget:
            r -= self.config.penalty
        return r

    def _start(self, seed_index: int):
        """Training seed ``seed_index``'s initial world and its budget (a counterexample
        from the validation worlds keeps their size)."""
        domain, budget = self.seed_domains[seed_index]
        return domain.reset(self.seeds[seed_index]), budget

    def reduce(self, program: Program, seed_index: int, closing: bool = False) -> Reduced:
        """REDUCE on training seed ``seed_index``; ``closing``: a solved hole was just
        closed with skip, so IF-MERGE may rejoin at a return (``return_merge``)."""
        world, b = self._start(seed_index)
        red = reduce(program, world, self.skills, self.alpha, self.mask, b.horizon, b.fuel, self.cycles,
                     self.noop_state, self.config.noop_keeps_merges, closing and self.config.return_merge, b)
        self.stats.steps += red.steps
        if (self.config.close_solved and red.partial and red.reward >= self.config.threshold - 1e-9
                and not self._fresh(red.program, red.hole)):
            closed = Program(replace_hole(red.program.body, red.hole, (Skip(),)), red.program.next_hole)
            return self.reduce(closed, seed_index, True)
        return red

    def _plain_solves(self, program: Program, seed_index: int) -> bool:
        red = self.plain(program, seed_index)
        return not red.partial and self._reward(red) >= self.config.threshold - 1e-9

    def plain(self, program: Program, seed_index: int, transparent: bool = False) -> Reduced:
        world, b = self._start(seed_index)
        red = run_plain(program, world, self.skills, self.alpha, self.mask, b.horizon, b.fuel, transparent, self.cycles,
                        b)
        self.stats.steps += red.steps
        self.stats.evaluations += 1
        return red

    def child_run(self, program: Program, seed_index: int, parent: ParentRuns) -> Reduced | None:
        """The plain run of ``program`` from its parent's (see :class:`ParentRuns`), or None."""
        stopped = parent.runs.get(seed_index)
        if stopped is None:
            return None
        chain = parent.chain(program)
        if chain is None:
            return None
        self.stats.evaluations += 1
        if stopped.hole != parent.hole:
            return stopped
        b = self.seed_domains[seed_index][1]
        red = resume_plain(program, chain, stopped, self.skills, self.alpha, b.horizon, b.fuel, self.cycles, b,
                           lambda: self._start(seed_index)[0])
        self.stats.steps += red.steps - stopped.steps
        return red

    def parent_runs(self, entry: "Entry") -> ParentRuns:
        runs = {k: self.plain(entry.program, k) for k in range(len(self.seeds)) if k != entry.seed_index}
        return ParentRuns(entry.program, entry.hole, runs)

    def seed_reward(self, program: Program, seed_index: int, parent: ParentRuns | None = None) -> float:
        """A partial program's reward on one training seed (see :meth:`evaluate`)."""
        red = self.child_run(program, seed_index, parent) if parent is not None else None
        if red is None:
            red = self.plain(program, seed_index)
        r = self._reward(red)
        if red.hole is not None and self._fresh(program, red.hole):
            r = max(r, self._reward(self.plain(program, seed_index, transparent=True)))
        return r

    def _fresh(self, program: Program, hole: int) -> bool:
        """Whether ``hole`` is the body of a conditional LAZYBRANCH just added (cached per program)."""
        cache = self._fresh_cache
        if cache[0] is not program:
            cache[0], cache[1] = program, {}
        found = cache[1].get(hole)
        if found is None:
            found = cache[1][hole] = bool(find_pending_options(program.body, hole))
        return found

    def evaluate(self, program: Program, known: tuple[int, float] | None = None,
                 parent: ParentRuns | None = None) -> float:
        """EVAL: the program's mean reward over all N training seeds.

        A run stops at the first hole it reaches, with the reward collected so far.
        When that hole is the body of a conditional ACTION-LAZYBRANCH has just added,
        the seed scores the better of that and the run *without* the conditional:
        its body is still undetermined, and IF-ERASE can always turn it back into
        exactly that program.  (Scoring only the stop ranks every new conditional
        below its parent wherever the parent already earned reward, and the search
        drowns in the parent's siblings; scoring only the erased run charges it the
        non-termination penalty of a loop that has no exit yet.)
        """
        n = len(self.seeds) if self.config.eval_scope == "all" else min(len(self.seeds), known[0] + 1 if known else 1)
        total = 0.0
        for k in range(n):
            if known is not None and k == known[0]:
                total += known[1]
            else:
                total += self.seed_reward(program, k, parent)
        return total / n

    def per_seed(self, program: Program) -> list[float]:
        """Literal rewards per training seed (what "solves seed k" is judged by)."""
        return [self._reward(self.plain(program, k)) for k in range(len(self.seeds))]

    # -- the queue ---------------------------------------------------------------------
    def push(self, red: Reduced, seed_index: int, reward: float, parent: ParentRuns | None = None) -> None:
        """Queue REDUCE's program with its EVAL (computed only for a program not seen before)."""
        before = len(self.seen)
        self.seen.add((red.program.body, seed_index))  # hashes the program once
        if len(self.seen) == before:
            self.stats.duplicates += 1
            return
        entry = Entry(red.program, red.hole, self.evaluate(red.program, (seed_index, reward), parent), seed_index,
                      red.steps)
        priority = queue_priority(entry.reward, cost(entry.program.body), self.config)
        # Ties (common: rewards are sparse) go to the program that got further on its
        # seed, then to the oldest entry; the paper leaves tie-breaking open.
        heapq.heappush(self.queue, (-priority, -entry.progress, next(self._tiebreak), entry))
        self.stats.queue_max = max(self.stats.queue_max, len(self.queue))

    def expansions(self, program: Program, hole: int):
        """EXPAND: every production of the block nonterminal ``??C ::= ??c; ??C | skip``."""
        options = find_pending_options(program.body, hole)
        for cond in options or (None,):
            for name, args in self.config.actions:
                yield Program(replace_hole(program.body, hole, (Act(name, args), Hole(hole)), cond), program.next_hole)
            if not options:  # an if whose body is only `skip` can never merge (IF-MERGE-FAIL)
                yield Program(replace_hole(program.body, hole, (Skip(),)), program.next_hole)

    def _advance(self) -> None:
        """Lines 4-7: REDUCE the best program on seed i; move on while it already solves it."""
        n = len(self.seeds)
        while True:
            if self.i >= n:
                rewards = self.per_seed(self.best)
                failing = [k for k, r in enumerate(rewards) if r < self.config.threshold - 1e-9]
                if not failing:
                    counterexample = self._counterexample()
                    if counterexample is None:
                        self.solved = True
                        self.best_reward = sum(rewards) / n
                        return
                    seed, k = counterexample
                    self.seeds.append(seed)
                    self.seed_domains.append(self.validation_domains[k])
                    n += 1
                    # EVALs over a different set of seeds do not compare: start the
                    # monotone bar again from the best program's EVAL over the new set
                    self.moved_on_reward = self.evaluate(self.best)
                    failing = [n - 1]
                self.i = failing[0]
            red = self.reduce(self.best, self.i)
            if red.program is None:
                return
            r = self._reward(red)
            if not red.partial and r >= self.config.threshold - 1e-9:
                self.best = red.program
                self.i += 1
                continue
            if self.config.plain_pass and red.partial and self._plain_solves(self.best, self.i):
                self.i += 1
                continue
            self.push(red, self.i, r)
            return

    def plain_seed(self, seed: int, k: int = 0) -> Reduced:
        """The best program's plain run from validation seed ``seed`` in validation domain ``k``."""
        domain, b = self.validation_domains[k]
        red = run_plain(self.best, domain.reset(seed), self.skills, self.alpha, self.mask,
                        b.horizon, b.fuel, cycles=self.cycles, budget=b)
        self.stats.steps += red.steps
        return red

    def _moves_on(self, reward: float, seed_index: int) -> bool:
        """Whether line 17 may move on with a program of EVAL ``reward`` that solves seed
        ``seed_index``: always, unless ``monotone``; then only if it does not lower the
        EVAL, and raises it when it solves a seed behind the search's current one."""
        if not self.config.monotone:
            return True
        if seed_index >= self.i:
            return reward >= self.moved_on_reward - 1e-9
        return reward > self.moved_on_reward + 1e-9

    def _counterexample(self) -> tuple[int, int] | None:
        """The first validation seed the best program does not solve, with its domain's
        index (removed from the pool).  The seeds left in the pool come first; once they
        all pass, those that earlier best programs passed are checked again, so a
        program is only accepted if it passes every validation seed."""
        earlier, self.passed = self.passed, []
        for pool in (self.validation, earlier):
            while pool:
                item = pool.pop(0)
                if self._reward(self.plain_seed(*item)) < self.config.threshold - 1e-9:
                    self.passed.extend(earlier)
                    return item
                self.passed.append(item)
        return None

    # -- Algorithm 1 ----------------------------------------------------------------------
    def run(
        self,
        time_budget: float | None = None,
        max_candidates: int | None = None,
        progress: Callable[["PBRProg"], None] | None = None,
        should_stop: Callable[[], bool] | None = None,
    ) -> ProgResult:
        """Search until solved or a budget is reached; budgets count from this call."""
        with paused_gc():
            return self._run(time_budget, max_candidates, progress, should_stop)

    def _run(self, time_budget, max_candidates, progress, should_stop) -> ProgResult:
        start = time.perf_counter()
        limits = Limits(time_budget, max_candidates, should_stop, self.stats.candidates)
        report = Progress(progress)
        status = Status.BUDGET
        if not self.started:
            self.started = True
            self._advance()
        while not self.solved:
            if not self.queue:
                status = Status.EXHAUSTED
                break
            stop = limits.reached(self.stats.candidates)
            if stop is not None:
                status = stop
                break
            entry = heapq.heappop(self.queue)[-1]
            if entry.reward > self.best_reward:  # line 10
                self.best, self.best_reward = entry.program, entry.reward
            if entry.hole is None:  # line 11: complete programs are not expanded
                continue
            parent = self.parent_runs(entry) if self.config.resume_eval and len(self.seeds) > 1 else None
            for candidate in self.expansions(entry.program, entry.hole):  # lines 12-13
                self.stats.candidates += 1
                red = self.reduce(candidate, entry.seed_index)  # lines 14-15
                if red.program is None:
                    self.stats.pruned += 1
                    continue
                r = self._reward(red)
                if not red.partial and r >= self.config.threshold - 1e-9:  # line 16
                    reward = self.evaluate(red.program)  # over all N seeds, as line 22
                    if self._moves_on(reward, entry.seed_index):
                        self.best, self.i = red.program, entry.seed_index + 1  # line 17
                        self.best_reward = self.moved_on_reward = reward
                        self._advance()  # line 18, then lines 4-7 on the next seed
                        break
                if not red.partial:
                    # Complete but short of xi on its seed: line 11 would never expand it, so
                    # it is not queued (or EVALed); only "best so far" could have used it.
                    self.stats.dead += 1
                    continue
                self.push(red, entry.seed_index, r, parent)
            report.tick(self)
        if self.solved:
            status = Status.SOLVED
        self.stats.elapsed += time.perf_counter() - start
        report.done(self)
        return ProgResult(status, self.best, self.best_reward, min(self.i, len(self.seeds)), self.stats)
