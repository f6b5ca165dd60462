"""From a task file to a program and its record: set up a method's search, run it, evaluate, write.

The record (JSON) holds: task, method, seed, wall time, candidates evaluated,
simulator steps, training reward, evaluation reward over the evaluation seeds,
and the program text.  Outputs are written atomically, so an interrupted run
leaves the previous files or the new ones, never half of either.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import operator
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pbrlang.domains.base import Domain
from pbrlang.fileio import write_atomic
from pbrlang.lang import ast as A
from pbrlang.lang.parser import parse
from pbrlang.lang.printer import print_program
from pbrlang.lang.errors import Diagnostic, PbrError
from pbrlang.parallel import PoolAttempts, PoolLeaves, WorkerLost, evaluator
from pbrlang.synth.complete import PBRProg, ProgResult, SearchConfig, SearchStats
from pbrlang.synth.enum import EnumR, EnumS
from pbrlang.synth.enum_sketches import EnumSketches
from pbrlang.synth.heldout import eval_target, held_out_status, next_validation
from pbrlang.synth.leaves import SerialLeaves
from pbrlang.synth.library import Library, load_library
from pbrlang.synth.loop import SearchLoop, Status
from pbrlang.synth.methods import METHODS, default_method, method_label
from pbrlang.synth.mcts import PBRSket, SketConfig, SketResult
from pbrlang.synth.outputs import Paths, paths_for
from pbrlang.synth.program import Hole, Program, SketchError, Skip, finalize, from_ast, literals, to_ast
from pbrlang.synth.sketch import to_text
from pbrlang.synth.task import Task, episode_budget

TRAIN_SEED_BASE = 1_000_000
"""Training seeds are drawn from here up, disjoint from the evaluation seeds 0..E-1."""


def train_seeds(task: Task, seed: int) -> tuple[int, ...]:
    """The N training seeds of run ``seed``: reproducible, disjoint from evaluation seeds."""
    return tuple(TRAIN_SEED_BASE + seed * task.train_seeds + k for k in range(task.train_seeds))


VERIFY_SEED_BASE = TRAIN_SEED_BASE + 900_000
"""A library procedure is re-checked on its own task from these seeds: apart from the
evaluation seeds (0..E-1) and from the training and validation seeds of every search."""


def verify_seeds(n: int) -> range:
    """The ``n`` seeds a library procedure is re-checked on (from ``VERIFY_SEED_BASE``)."""
    return range(VERIFY_SEED_BASE, VERIFY_SEED_BASE + n)


def validation_seeds(task: Task, seed: int) -> tuple[int, ...]:
    base = TRAIN_SEED_BASE + 500_000 + seed * task.validation_seeds
    return tuple(range(base, base + task.validation_seeds))


def sketch_program(text: str, domain: Domain, file: str = "<sketch>") -> Program:
    return from_ast(parse(text, file), domain.signature)


class EvaluationSkipped(Exception):
    """Raised by ``eval_progress`` to skip the final evaluation (the program is still written)."""


@dataclass
class Synthesis:
    """A finished (or interrupted) synthesis run."""

    task: Task
    seed: int
    result: ProgResult
    program_text: str
    annotated_text: str
    record: dict


def prepare(task: Task, domain: Domain) -> Library | None:
    """Add the task's library procedures to ``domain``'s signature (once); the library."""
    if task.library is None:
        return None
    lib = getattr(domain, "library", None)
    if lib is None:
        lib = load_library(task.library_dir(), domain.signature)
        domain.signature = lib.signature(domain.signature)  # this domain object's DSL only
        domain.library = lib
    return lib


def offer_library(task: Task, domain: Domain) -> Task:
    """The task with its library procedures among its actions (§4.3): each procedure it is
    offered (``procedures``; all when unset) on every tuple of distinct objects the task
    names.  Lifting gives each object its own parameter (Fig. 18), so a procedure never
    did what a call with a repeated object asks."""
    lib = prepare(task, domain)
    if lib is None:
        return task
    procs = lib.procedures
    named = _objects_named(task)
    offered = procs if task.procedures is None else set(task.procedures) & set(procs)
    ground = domain.signature.ground_skills()
    extra = [f"{n}({', '.join(a)})" for n, a in ground
             if n in offered and (named is None or set(a) <= named) and len(set(a)) == len(a)]
    actions = list(task.actions) if task.actions is not None else [
        f"{n}({', '.join(a)})" if a else n for n, a in ground if n not in procs] + ["return"]
    return dataclasses.replace(task, actions=tuple(dict.fromkeys(actions + extra)))


def _objects_named(task: Task) -> set[str] | None:
    """The objects the task's own predicates and actions mention (``present(key)``
    names ``key``), or None when they name none.  Library procedures are offered
    on these objects only: each instance is one more action."""
    specs = [*(task.predicates or ()), *(task.actions or ())]
    named = {a.strip() for spec in specs for m in re.finditer(r"\(([^)]*)\)", spec)
             for a in m.group(1).split(",") if a.strip()}
    return named or None


def configure(task: Task, domain: Domain, seed: int) -> SearchConfig:
    task = offer_library(task, domain)
    lib = prepare(task, domain)
    sig = domain.signature
    return SearchConfig(
        procedures=tuple(lib.skills(sig).items()) if lib is not None else (),
        actions=task.ground_actions(sig),
        predicate_mask=task.predicate_mask(sig),
        train_seeds=train_seeds(task, seed),
        validation_seeds=validation_seeds(task, seed),
        validation_env_args=tuple(sorted(task.validation_env_args.items())),
        validation_envs=task.validation_envs,
        threshold=task.threshold,
        lam=task.lam,
        cost_only=task.cost_only,
        penalty=task.nontermination_penalty,
        budget=episode_budget(task),
        eval_scope=task.eval_scope,
        noop_keeps_merges=task.noop_keeps_merges,
        return_merge=task.return_merge,
        plain_pass=task.plain_pass,
    )


def conditions(config: SearchConfig) -> tuple[tuple[int, bool], ...]:
    """Loop conditions for sketches: every task predicate, positive and negated."""
    return literals(config.predicate_mask)


def sket_config(task: Task, config: SearchConfig, domain: Domain) -> SketConfig:
    starts: tuple[int, ...] = ()
    if task.prune_start_loops and not task.leading_hole:
        alpha = domain.abstraction()
        starts = tuple(alpha(domain.reset(s)) for s in config.train_seeds)
    return SketConfig(conditions(config), cp=task.cp, sim_candidates=task.sim_candidates,
                      max_loops=task.max_loops, nested=task.nested_loops, batch=task.mcts_batch,
                      leading_hole=task.leading_hole, widening=task.widening, backup=task.mcts_backup,
                      start_states=starts, stall=task.mcts_stall)


class Search:
    """One method's search, run to a budget; ``extra`` goes into the record."""

    def __init__(self, task: Task, domain: Domain, sketch: str | None, seed: int, method: str, workers: int):
        self.task, self.domain, self.method = task, domain, method
        self.config = configure(task, domain, seed)
        self.sketch_text = sketch
        self.mcts: PBRSket | None = None
        self.leaves = None
        self.inner: SearchLoop | None = None
        self.error: str | None = None
        """Why the search ended early other than by a stop (a worker died), for the record."""
        if method in ("prog", "sket+enumr") and sketch is not None:
            start = sketch_program(sketch, domain)
            self.inner = (PBRProg(domain, start, self.config) if method == "prog"
                          else EnumR(domain, start, self.config, loops=False))
        elif method == "prog":
            raise SketchError("--method prog completes a given loop sketch: give --sketch or `sketch =` in the task")
        elif method in ("pbr", "sket+enumr"):
            low = "prog" if method == "pbr" else "enumr"
            # workers rebuild the domain the CLI made (--env-arg included) from its id and args
            env, env_args = domain.id or task.env, domain.env_args if domain.id else task.env_args
            self.leaves = (SerialLeaves(env, env_args, self.config, low, domain) if workers <= 1
                           else PoolLeaves(env, env_args, self.config, low, workers))
            self.mcts = PBRSket(self.leaves, sket_config(task, self.config, domain))
        elif method == "enumr":
            self.inner = EnumR(domain, Program((Hole(0),), 1), self.config, loops=True)
        elif method == "enums":
            self.inner = EnumS(domain, self.config)
        elif method == "enums+prog":
            self.inner = EnumSketches(domain, self.config, sket_config(task, self.config, domain))
        else:
            raise SketchError(f"unknown method {method!r}; have {', '.join(METHODS)}")

    def run(self, progress, should_stop) -> tuple[ProgResult, dict]:
        t = self.task
        try:
            if self.mcts is None:
                result = self.inner.run(t.time_budget_s, t.max_candidates, progress, should_stop)
                extra = {"seeds": list(self.inner.seeds)}
                if isinstance(self.inner, EnumSketches):
                    extra.update(self.inner.record())
                return result, extra
            try:
                r = self.mcts.run(t.time_budget_s, t.max_candidates, progress, should_stop)
            except WorkerLost as e:  # the tree so far still has a best program
                r = SketResult(Status.INTERRUPTED, self.mcts.best, self.mcts.root.size(), self.mcts.stats)
                self.error = str(e)
        finally:
            if self.leaves is not None:
                self.leaves.close()
        best = r.best
        names = [_pred_text(n, a) for n, a in self.domain.signature.ground_predicates()]
        error = {"error": self.error} if self.error else {}
        stats = SearchStats(candidates=r.stats.candidates, evaluations=r.stats.evaluations, steps=r.stats.steps,
                            elapsed=r.stats.elapsed)
        if best is None:
            result = ProgResult(r.status, Program((), 0), float("-inf"), 0, stats)
            return result, {"seeds": list(self.config.train_seeds), "sketch_found": None,
                            "mcts_iterations": r.stats.iterations, "tree_size": r.tree_size, "leaves": r.stats.leaves,
                            **error}
        solved = len(best.seeds) if best.status == Status.SOLVED else best.seeds_solved
        result = ProgResult(r.status, best.program, best.quality, solved, stats)
        return result, {
            "seeds": list(best.seeds),
            "sketch_found": to_text(best.leaf, names),
            "mcts_iterations": r.stats.iterations,
            "tree_size": r.tree_size,
            "leaves": r.stats.leaves,
            **error,
        }


def luby(i: int) -> int:
    """The i-th term (from 1) of Luby, Sinclair and Zuckerman's (1993) restart sequence
    1, 1, 2, 1, 1, 2, 4, 1, 1, 2, 1, 1, 2, 4, 8, ...: within a log factor of the best
    fixed restart limit for any distribution of run lengths, that distribution unknown."""
    while True:
        k = i.bit_length()
        if i == (1 << k) - 1:
            return 1 << (k - 1)
        i -= (1 << (k - 1)) - 1


def attempt_limit(task: Task, k: int) -> int:
    """Attempt k's candidates: ``restart_candidates`` times ``restart_growth ** k``, or
    times ``luby(k + 1)`` with ``restart_schedule = "luby"``."""
    factor = luby(k + 1) if task.restart_schedule == "luby" else task.restart_growth ** k
    return int(task.restart_candidates * factor)


RESTART_STRIDE = 1000
"""Attempt k of run seed s searches as run seed ``s + RESTART_STRIDE * k`` (its own
training and validation seeds; trials use seeds below the stride)."""


def run_attempts(task: Task, domain: Domain, sketch: str | None, seed: int, method: str, workers: int,
                 progress=None, should_stop=None) -> tuple[ProgResult, dict]:
    """The search of run ``seed``, restarted while unsolved (task key ``restart_candidates``).

    Attempt 0 is run ``seed``'s search with at most ``restart_candidates`` candidates;
    attempt k searches afresh from other training seeds (:data:`RESTART_STRIDE`) with
    ``restart_growth`` times the previous attempt's candidates (or Luby's sequence of
    multiples, :func:`attempt_limit`), until one is solved or the task's time or
    candidate budget is spent.  The limits count candidates, so a run seed gives the same
    attempts and program on any machine, unless the time budget cuts the last one.  The
    result is the solved attempt's (else the best training reward's), with the counts of
    all attempts; without the key there is one attempt, the plain search.  With several
    workers, the attempts may run side by side (:func:`parallel_restarts`).
    """
    if not task.restart_candidates:
        return Search(task, domain, sketch, seed, method, workers).run(progress, should_stop)
    if workers > 1 and domain.id and parallel_restarts(task):
        return _parallel_attempts(task, domain, sketch, seed, method, workers, progress, should_stop)
    start = time.perf_counter()
    done: list[tuple[ProgResult, dict]] = []
    spent = 0
    for k in itertools.count():
        left_time = task.time_budget_s - (time.perf_counter() - start)
        left_cands = task.max_candidates - spent
        if k and (left_time <= 0 or left_cands <= 0):
            break
        limit = min(attempt_limit(task, k), left_cands)
        attempt_task = dataclasses.replace(task, time_budget_s=left_time, max_candidates=limit)
        done.append(Search(attempt_task, domain, sketch, seed + RESTART_STRIDE * k, method, workers).run(
            progress, should_stop))
        spent += done[-1][0].stats.candidates
        if done[-1][0].status in (Status.SOLVED, Status.INTERRUPTED):
            break
    return _outcome(done, seed)


def parallel_restarts(task: Task) -> bool:
    """Whether the task's attempts run side by side (``parallel_restarts``; unset: for
    equal attempts and Luby's, whose many short attempts gain more from it than one
    search gains from its workers)."""
    if task.parallel_restarts is not None:
        return task.parallel_restarts
    return task.restart_schedule == "luby" or task.restart_growth == 1


def _parallel_attempts(task: Task, domain: Domain, sketch: str | None, seed: int, method: str, workers: int,
                       progress=None, should_stop=None) -> tuple[ProgResult, dict]:
    """:func:`run_attempts` with attempts side by side, one per worker, each serial: attempt
    k + 1 starts before attempt k has failed.  The result is the first attempt that
    solves once all before it have not, exactly as one after another (unless the time
    budget cuts an attempt); later attempts still running are dropped.  An attempt whose
    candidate limit depends on what the ones before it spend (``max_candidates``) waits
    for them.  The search time is the wall time until the result is known."""
    start = time.perf_counter()
    pool = PoolAttempts(domain.id, domain.env_args, sketch, method, workers)
    done: dict[int, tuple[ProgResult, dict]] = {}
    limits: dict[int, int] = {}
    live = AttemptsView()
    k = 0
    launching = True
    try:
        while True:
            j = 0
            while j in done and done[j][0].status not in (Status.SOLVED, Status.INTERRUPTED):
                j += 1
            while launching and j not in done and pool.idle():
                before = [done[i][0].stats.candidates if i in done else limits[i] for i in range(k)]
                left_cands = task.max_candidates - sum(before)
                if left_cands < attempt_limit(task, k) and len(done) < k:
                    break  # its limit depends on what the attempts running spend
                left_time = task.time_budget_s - (time.perf_counter() - start)
                if k and (left_time <= 0 or left_cands <= 0):
                    launching = False
                    break
                limits[k] = min(attempt_limit(task, k), left_cands)
                pool.start(k, dataclasses.replace(task, time_budget_s=left_time, max_candidates=limits[k]),
                           seed + RESTART_STRIDE * k)
                k += 1
            if j in done or not pool.running:
                elapsed = time.perf_counter() - start
                break  # decided: attempt j solved (or was interrupted), or nothing is left to run
            if launching and should_stop is not None and should_stop():
                launching = False
                for r in pool.running:
                    pool.stop(r)
            for msg in pool.receive(0.1):
                if msg[0] == "done":
                    done[msg[1]] = (msg[2], msg[3])
                    live.candidates[msg[1]] = msg[2].stats.candidates
                    live.best_reward = max(live.best_reward, msg[2].train_reward)
                else:
                    live.candidates[msg[1]] = msg[2]
                    live.best_reward = max(live.best_reward, msg[3])
            if progress is not None:
                live.running = tuple(sorted(pool.running))
                progress(live)
    finally:
        pool.close()
    used = [done[i] for i in range(min(j + 1, len(done)))]
    result, extra = _outcome(used, seed)
    stats = dataclasses.replace(result.stats, elapsed=elapsed)
    return dataclasses.replace(result, stats=stats), {**extra, "attempt_workers": workers}


class AttemptsView:
    """What the progress display shows of attempts side by side."""

    def __init__(self):
        self.candidates: dict[int, int] = {}
        self.best_reward = float("-inf")
        self.running: tuple[int, ...] = ()

    @property
    def stats(self) -> SearchStats:
        return SearchStats(candidates=sum(self.candidates.values()))


def _outcome(done: list[tuple[ProgResult, dict]], seed: int) -> tuple[ProgResult, dict]:
    """The result of attempts 0.. in order (``done``): the solved one's, else the best
    training reward's, with the counts of all of them."""
    total = _total([result.stats for result, _ in done])
    attempts: list[dict] = []
    best: tuple[ProgResult, dict] | None = None
    for k, (result, extra) in enumerate(done):
        st = result.stats
        attempts.append({"seed": seed + RESTART_STRIDE * k, "status": str(result.status), "candidates": st.candidates,
                         "search_time_s": round(st.elapsed, 4), "train_reward": result.train_reward})
        if best is None or result.status == Status.SOLVED or result.train_reward > best[0].train_reward:
            best = (result, extra)
    result, extra = best
    status = result.status if result.status == Status.SOLVED else Status(attempts[-1]["status"])
    status = Status.BUDGET if status == Status.EXHAUSTED else status  # the loop goes on after an exhausted attempt while budget is left
    return dataclasses.replace(result, status=status, stats=total), {**extra, "attempts": attempts}


def attempts_text(record: dict) -> str:
    """`` after 2 restarts (seeds 1, 1001, 2001)`` for a record whose search restarted, else ``""``."""
    attempts = record.get("attempts") or ()
    if len(attempts) < 2:
        return ""
    n = len(attempts) - 1
    return f" after {n} restart{'s' if n > 1 else ''} (seeds {', '.join(str(a['seed']) for a in attempts)})"


def _pred_text(name: str, args: tuple[str, ...]) -> str:
    return f"{name}({', '.join(args)})"


def synthesize(
    task: Task,
    domain: Domain,
    sketch: str | None,
    seed: int = 0,
    progress: Callable | None = None,
    should_stop: Callable[[], bool] | None = None,
    eval_progress: Callable[[int], None] | None = None,
    method: str | None = None,
    workers: int = 1,
) -> Synthesis:
    """Run ``method`` (default: PBR_Prog on a given sketch, else full PBR), then evaluate.

    A program that passes its training seeds but not the evaluation is ``overfit``; while
    budget and ``validation_rounds`` are left the search then starts again with more
    validation worlds (:mod:`~pbrlang.synth.heldout`).  The record is the round that
    solved, else the overfit round with the best evaluation reward (a later round that
    ends unsolved does not replace it); its counts and times are those of all rounds.

    ``eval_progress(n)`` is told of the seeds evaluated (0 before the first, and now
    and then while a pool works); it may raise :class:`EvaluationSkipped` to skip the
    evaluation: the record then says ``"evaluated": false``.  A search that found no
    program gives ``skip;``, so what is written always parses."""
    start = time.perf_counter()
    method = method or default_method(sketch)
    rounds: list[Round] = []
    round_task = task
    while True:
        result, extra = run_attempts(round_task, domain, sketch, seed, method, workers, progress, should_stop)
        rounds.append(_evaluate(task, domain, result, extra, round_task.validation_seeds, workers, eval_progress))
        spent_time = time.perf_counter() - start
        spent = sum(r.result.stats.candidates for r in rounds)
        if (rounds[-1].status != Status.OVERFIT or len(rounds) > task.validation_rounds
                or spent_time >= task.time_budget_s or spent >= task.max_candidates
                or (should_stop is not None and should_stop())):
            break
        round_task = dataclasses.replace(task, validation_seeds=next_validation(round_task.validation_seeds),
                                         time_budget_s=task.time_budget_s - spent_time,
                                         max_candidates=task.max_candidates - spent)
    kept = max(rounds, key=Round.rank)
    stats = _total([r.result.stats for r in rounds])
    result = dataclasses.replace(kept.result, status=kept.status, stats=stats)
    ev = kept.ev
    sig = domain.signature
    wall = time.perf_counter() - start
    text = print_program(kept.plain_ast)
    annotated = print_program(dataclasses.replace(to_ast(kept.final, sig, annotations=True),
                                                  imports=kept.plain_ast.imports))
    extra = dict(kept.extra)
    eval_steps = sum(r.ev.total_steps for r in rounds if r.ev is not None)
    record = {
        "task": task.name,
        "task_file": task.path,
        "env": task.env,
        "env_args": domain.env_args if domain.id else task.env_args,
        "method": method,
        "method_label": method_label(method, sketch),
        "seed": seed,
        "status": str(result.status),
        "sketch": sketch,
        "wall_time_s": round(wall, 4),
        "search_time_s": round(result.stats.elapsed, 4),
        "candidates": result.stats.candidates,
        "evaluations": result.stats.evaluations,
        "pruned": result.stats.pruned,
        "simulator_steps": result.stats.steps + eval_steps,
        "train_seeds": extra.pop("seeds"),
        "validation_seeds": kept.validation_seeds,
        "seeds_solved": result.seeds_solved,
        "train_reward": result.train_reward,
        "eval_seeds": task.eval_seeds,
        "eval_target": eval_target(task),
        "evaluated": ev is not None,
        "eval_reward": ev.mean_reward if ev is not None else None,
        "eval_std": ev.std_reward if ev is not None else None,
        "eval_success_rate": ev.success_rate if ev is not None else None,
        "eval_budget_stops": ev.budget_stops_by if ev is not None else None,
        **({f"eval_{k}": v for k, v in ev.extras.items()} if ev is not None else {}),
        "lambda": task.lam,
        "workers": workers,
        **extra,
        **({"rounds": [r.summary() for r in rounds]} if len(rounds) > 1 else {}),
        "program": text,
    }
    return Synthesis(task, seed, result, text, annotated, record)


@dataclass
class Round:
    """One search of :func:`synthesize` and the evaluation of its program."""

    result: ProgResult
    extra: dict
    validation_seeds: int
    final: Program
    plain_ast: A.Program
    ev: object | None
    """The evaluation (None: skipped)."""
    status: Status
    """The search's status, ``overfit`` where the evaluation says so."""

    def rank(self) -> tuple:
        """Which round's program a run keeps: solved, then overfit with the best evaluation
        reward (``max`` keeps the first of equals: ties go to the earliest round)."""
        overfit = self.status == Status.OVERFIT  # (so it was evaluated)
        return self.status == Status.SOLVED, overfit, self.ev.mean_reward if overfit else 0.0

    def summary(self) -> dict:
        st = self.result.stats
        return {"validation_seeds": self.validation_seeds, "status": str(self.status), "candidates": st.candidates,
                "search_time_s": round(st.elapsed, 4), "train_reward": self.result.train_reward,
                "eval_reward": self.ev.mean_reward if self.ev is not None else None}


def _evaluate(task: Task, domain: Domain, result: ProgResult, extra: dict, validation: int, workers: int,
              eval_progress: Callable[[int], None] | None) -> Round:
    """The search's program, finished and linked, and its evaluation on the evaluation seeds."""
    final = Program(finalize(result.program.body), result.program.next_hole)
    if not final.body:
        if result.status == Status.SOLVED:
            raise PbrError(Diagnostic(
                f"the task is solved before any action (threshold {task.threshold:g} on every training "
                "seed): there is nothing to synthesize; raise the threshold", task.path or "<task>"))
        final = Program((Skip(),), final.next_hole)
    plain_ast = to_ast(final, domain.signature, annotations=False)
    lib = prepare(task, domain)
    runnable = plain_ast
    if lib is not None:  # the program imports the library procedures it calls
        used = {s.name for s in A.walk(plain_ast.body) if isinstance(s, A.Call)}
        plain_ast = dataclasses.replace(plain_ast, imports=lib.imports_for(used))
        runnable = lib.link(plain_ast)
    try:
        if eval_progress is not None:
            eval_progress(0)
        ev = evaluator(workers).evaluate(
            runnable, domain, range(task.eval_seeds), episode_budget(task), progress=eval_progress
        )
    except EvaluationSkipped:
        ev = None
    status = held_out_status(task, result.status, ev.mean_reward if ev is not None else None)
    return Round(result, extra, validation, final, plain_ast, ev, status)


def _total(stats: list[SearchStats]) -> SearchStats:
    """The sums of several searches' counts (the largest queue)."""
    total = SearchStats()
    for st in stats:
        for f in dataclasses.fields(total):
            merge = max if f.name == "queue_max" else operator.add
            setattr(total, f.name, merge(getattr(total, f.name), getattr(st, f.name)))
    return total


def rounds_text(record: dict) -> str:
    """`` after 2 validation rounds (100, 200 worlds)`` for a record whose search started
    again with more validation worlds, else ``""``."""
    rounds = record.get("rounds") or ()
    if len(rounds) < 2:
        return ""
    n = len(rounds) - 1
    worlds = ", ".join(str(r["validation_seeds"]) for r in rounds[1:])
    return f"; searched again {n} time{'s' if n > 1 else ''} with more validation worlds ({worlds})"


def eval_text(record: dict) -> str:
    """``eval reward 0.9800 over 1000 seeds``, or that the program was not evaluated."""
    if not record.get("evaluated", True):
        return f"not evaluated (skipped; {record['eval_seeds']} eval seeds)"
    return f"eval reward {record['eval_reward']:.4f} over {record['eval_seeds']} seeds"


def write_outputs(s: Synthesis, out_dir: Path, annotate: bool, overwrite: bool = True) -> Paths:
    """``<out>/<name>.pbr`` (annotated with ``annotate``) and ``<out>/<name>.json``; without
    ``overwrite``, beside a better result already there (:func:`~pbrlang.synth.outputs.paths_for`)."""
    header = (
        f"// {s.task.name}: synthesized by pbrlang ({s.record['method_label']}, seed {s.seed}, {s.record['status']});\n"
        f"// {eval_text(s.record)}\n"
    )
    paths = paths_for(out_dir, s.task.name, s.record, overwrite)
    write_atomic(paths.program, header + (s.annotated_text if annotate else s.program_text))
    write_atomic(paths.record, json.dumps(s.record, indent=2) + "\n")
    return paths
