"""From a task file to a program and its record: set up PBR_Prog, run it, evaluate, write.

The record (JSON) holds: task, method, seed, wall time, candidates evaluated,
simulator steps, training reward, evaluation reward over the evaluation seeds,
and the program text.  Outputs are written atomically, so an interrupted run
leaves the previous files or the new ones, never half of either.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pbrlang.domains.base import Domain
from pbrlang.fileio import write_atomic
from pbrlang.lang.parser import parse
from pbrlang.lang.printer import print_program
from pbrlang.runtime.evaluate import SerialEvaluator
from pbrlang.runtime.outcome import Budget
from pbrlang.synth.complete import PBRProg, ProgResult, SearchConfig
from pbrlang.synth.program import Program, finalize, from_ast, to_ast
from pbrlang.synth.task import Task

TRAIN_SEED_BASE = 1_000_000
"""Training seeds are drawn from here up, disjoint from the evaluation seeds 0..E-1."""


def train_seeds(task: Task, seed: int) -> tuple[int, ...]:
    """The N training seeds of run ``seed``: reproducible, disjoint from evaluation seeds."""
    return tuple(TRAIN_SEED_BASE + seed * task.train_seeds + k for k in range(task.train_seeds))


def validation_seeds(task: Task, seed: int) -> tuple[int, ...]:
    base = TRAIN_SEED_BASE + 500_000 + seed * task.validation_seeds
    return tuple(range(base, base + task.validation_seeds))


def sketch_program(text: str, domain: Domain, file: str = "<sketch>") -> Program:
    return from_ast(parse(text, file), domain.signature)


@dataclass
class Synthesis:
    """A finished (or interrupted) synthesis run."""

    task: Task
    seed: int
    result: ProgResult
    program_text: str
    annotated_text: str
    record: dict


def configure(task: Task, domain: Domain, seed: int) -> SearchConfig:
    sig = domain.signature
    return SearchConfig(
        actions=task.ground_actions(sig),
        predicate_mask=task.predicate_mask(sig),
        train_seeds=train_seeds(task, seed),
        validation_seeds=validation_seeds(task, seed),
        threshold=task.threshold,
        lam=task.lam,
        penalty=task.nontermination_penalty,
        budget=Budget(horizon=task.horizon),
        eval_scope=task.eval_scope,
    )


def synthesize(
    task: Task,
    domain: Domain,
    sketch: str,
    seed: int = 0,
    progress: Callable[[PBRProg], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    eval_progress: Callable[[int], None] | None = None,
) -> Synthesis:
    """Sket+PBR_Prog: complete ``sketch`` with Algorithm 1, then evaluate the program."""
    start = time.perf_counter()
    search = PBRProg(domain, sketch_program(sketch, domain), configure(task, domain, seed))
    result = search.run(task.time_budget_s, task.max_candidates, progress, should_stop)
    final = Program(finalize(result.program.body), result.program.next_hole)
    sig = domain.signature
    plain_ast = to_ast(final, sig, annotations=False)
    ev = SerialEvaluator().evaluate(
        plain_ast, domain, range(task.eval_seeds), Budget(horizon=task.horizon), progress=eval_progress
    )
    wall = time.perf_counter() - start
    text = print_program(plain_ast)
    annotated = print_program(to_ast(final, sig, annotations=True))
    record = {
        "task": task.name,
        "task_file": task.path,
        "env": task.env,
        "env_args": task.env_args,
        "method": "sket+prog",
        "seed": seed,
        "status": result.status,
        "sketch": sketch,
        "wall_time_s": round(wall, 4),
        "search_time_s": round(result.stats.elapsed, 4),
        "candidates": result.stats.candidates,
        "evaluations": result.stats.evaluations,
        "pruned": result.stats.pruned,
        "simulator_steps": result.stats.steps + ev.total_steps,
        "train_seeds": list(search.seeds),
        "validation_seeds": task.validation_seeds,
        "seeds_solved": result.seeds_solved,
        "train_reward": result.train_reward,
        "eval_seeds": task.eval_seeds,
        "eval_reward": ev.mean_reward,
        "eval_std": ev.std_reward,
        "eval_success_rate": ev.success_rate,
        "lambda": task.lam,
        "program": text,
    }
    return Synthesis(task, seed, result, text, annotated, record)


def write_outputs(s: Synthesis, out_dir: Path, annotate: bool) -> tuple[Path, Path]:
    """``<out>/<name>.pbr`` (annotated with ``annotate``) and ``<out>/<name>.json``."""
    header = (
        f"// {s.task.name}: synthesized by pbrlang (sket+prog, seed {s.seed}, {s.result.status});\n"
        f"// eval reward {s.record['eval_reward']:.4f} over {s.task.eval_seeds} seeds\n"
    )
    prog_path = out_dir / f"{s.task.name}.pbr"
    json_path = out_dir / f"{s.task.name}.json"
    write_atomic(prog_path, header + (s.annotated_text if annotate else s.program_text))
    write_atomic(json_path, json.dumps(s.record, indent=2) + "\n")
    return prog_path, json_path
