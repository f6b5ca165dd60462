"""Curriculum synthesis (§4.3): tasks in order, each solved one lifted into the library.

A curriculum file lists task files in order of complexity and names a library
directory::

    curriculum = ["findobject.toml", "multiroom-open.toml", "multiroom.toml"]
    library = "lib"          # relative to this file
    verify_seeds = 100       # how a procedure already in the library is re-checked

Each task is synthesized with every procedure already in the library among its
actions (all their well-typed ground instances, e.g. ``findobject(goal)``);
its program is then lifted to ``def <task name>(o1: T1, ...)`` over the objects it
uses (Fig. 18) and written to ``<library>/<task name>.pbr``, with the call that
solves the task in its header.  A task whose procedure is already there and
still reaches the threshold on ``verify_seeds`` seeds is skipped, so a stopped
curriculum resumes where it was.
"""

from __future__ import annotations

import dataclasses
import os
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pbrlang.domains.base import make
from pbrlang.lang import ast as A
from pbrlang.lang.errors import PbrError
from pbrlang.lang.parser import parse
from pbrlang.runtime.evaluate import SerialEvaluator
from pbrlang.synth import driver
from pbrlang.synth.library import load_library
from pbrlang.synth.outputs import OutputLock, check_dir
from pbrlang.synth.lift import lift, write_procedure
from pbrlang.synth.repair import Origin, repair_calls, repairs
from pbrlang.synth.task import (
    Task, check_task, episode_budget, load_task, override, read_curriculum, read_toml, with_overrides,
)

CALL_HEADER = re.compile(r"^// call: (\w+)\(([^)]*)\)$", re.M)


@dataclass(frozen=True)
class Curriculum:
    path: Path
    tasks: tuple[Path, ...]
    library: Path
    verify_seeds: int = 100
    repair: bool = False
    """Repair the library procedures an unsolved step's program gets stuck in
    (:mod:`~pbrlang.synth.repair`), then search the step again."""


def is_curriculum(path: str | Path) -> bool:
    try:
        return "curriculum" in read_toml(path)
    except PbrError:
        return False


def load_curriculum(path: str | Path) -> Curriculum:
    path = Path(path)
    return Curriculum(path, *read_curriculum(path))


@dataclass
class StepResult:
    task: str
    status: str
    """``solved``, ``skipped`` (its procedure verified), or the synthesis status."""
    call: str
    eval_reward: float | None
    """None when the evaluation was skipped."""
    record: dict | None = None


def _with_library(task: Task, lib: Path, domain) -> Task:
    """The task with the library directory ``lib`` and its procedures among the actions,
    but for the task's own procedure (left from an earlier run) and those that call it."""
    task = with_overrides(task, library=str(lib.resolve()))
    library = driver.prepare(task, domain)
    own = library.callers(procedure_name(task))
    offered = library.procedures if task.procedures is None else task.procedures
    offered = tuple(offered) + tuple(r for r, of in repairs(library).items() if of in offered)  # and their repairs
    return driver.offer_library(dataclasses.replace(task, procedures=tuple(p for p in offered if p not in own)), domain)


def procedure_name(task: Task) -> str:
    """The task's name as an identifier (``multiroom-open`` gives ``multiroom_open``)."""
    name = re.sub(r"\W", "_", task.name)
    return name if not name[:1].isdigit() else f"task_{name}"


def verify(lib: Path, task: Task, seeds: int) -> tuple[str, float] | None:
    """``(call, reward)`` if the task's procedure is in the library and still solves it, on
    ``seeds`` seeds apart from the evaluation seeds (a stopped curriculum resumes without
    having looked at them)."""
    file = lib / f"{procedure_name(task)}.pbr"
    if not file.exists():
        return None
    m = CALL_HEADER.search(file.read_text(encoding="utf-8"))
    if m is None:
        return None
    name, args = m.group(1), tuple(a.strip() for a in m.group(2).split(",") if a.strip())
    domain = make(task.env, **task.env_args)
    library = load_library(lib, domain.signature)
    if name not in library.procedures:  # its file imports a procedure no longer there
        return None
    program = library.link(A.Program(body=(A.Call(name, args),)))
    ev = SerialEvaluator().evaluate(program, domain, driver.verify_seeds(seeds), episode_budget(task))
    call = f"{name}({', '.join(args)})"
    return (call, ev.mean_reward) if ev.mean_reward >= task.threshold - 1e-9 else None


def load_step(file: Path, overrides: dict | None) -> Task:
    return override(load_task(file), "command line", **(overrides or {}))


def origin_name(lifted) -> str:
    """The procedure a repaired one (``findobject_doorkey``) repairs."""
    return lifted.procedure.name.rsplit("_", 1)[0]


def _origins(cur: Curriculum, overrides: dict | None) -> dict[str, Origin]:
    """Each lifted step's procedure in the library -> its step's task and solving call."""
    out = {}
    for file in cur.tasks:
        task = load_step(file, overrides)
        lib_file = cur.library / f"{procedure_name(task)}.pbr"
        m = CALL_HEADER.search(lib_file.read_text(encoding="utf-8")) if lib_file.exists() else None
        if m is not None:
            out[m.group(1)] = Origin(task, tuple(a.strip() for a in m.group(2).split(",") if a.strip()))
    return out


def _search(task: Task, domain, seed: int, display, should_stop, eval_progress, workers: int):
    live, progress = display(task) if display is not None else (None, None)
    try:
        return driver.synthesize(task, domain, task.sketch, seed, progress, should_stop=should_stop,
                                 eval_progress=eval_progress, workers=workers)
    finally:
        if live is not None:
            live.stop()


def run_curriculum(
    cur: Curriculum,
    seed: int = 0,
    workers: int = 1,
    log: Callable[[str], None] = print,
    should_stop: Callable[[], bool] | None = None,
    out_dir: Path | None = None,
    display: Callable | None = None,
    overrides: dict | None = None,
    on_result: Callable[[StepResult], None] | None = None,
    skip: Callable[[Task], bool] | None = None,
    overwrite: bool = True,
    eval_progress: Callable[[int], None] | None = None,
) -> list[StepResult]:
    """Synthesize the tasks in order.  Each task's program and record go to ``out_dir``
    (default: the task's own ``out_dir``) as ``pbrlang synth`` writes them;
    ``display(task)`` may return ``(live, progress)`` for a live view of each search;
    ``overrides`` are task settings applied to every task (e.g. ``time_budget_s``);
    ``on_result`` is told each task's result as soon as it is known; a task for
    which ``skip(task)`` holds is passed over (a bench that already has its result);
    ``overwrite`` and ``eval_progress`` are :func:`~pbrlang.synth.driver.write_outputs`'s
    and :func:`~pbrlang.synth.driver.synthesize`'s."""
    cur.library.mkdir(parents=True, exist_ok=True)
    results = []
    for i, file in enumerate(cur.tasks, 1):
        task = load_step(file, overrides)
        head = f"[{i}/{len(cur.tasks)}] {task.name}"
        if skip is not None and skip(task):
            log(f"{head}: already done")
            continue
        done = verify(cur.library, task, cur.verify_seeds)
        if done is not None:
            log(f"{head}: skipped, {done[0]} still solves it ({done[1]:.3f} over {cur.verify_seeds} seeds)")
            results.append(StepResult(task.name, "skipped", done[0], done[1]))
            if on_result is not None:
                on_result(results[-1])
            continue
        domain = make(task.env, **task.env_args)
        task = _with_library(task, cur.library, domain)
        check_task(task, domain.signature)
        calls = [a for a in task.actions if a.split("(")[0] in domain.library.procedures]
        missing = sorted(set(task.procedures or ()) - set(domain.library.procedures))
        stale = domain.library.broken.get(procedure_name(task))
        log(f"{head}: synthesizing with {len(domain.library.procedures)} library procedure(s)"
            + (f", offered as {', '.join(calls)}" if calls else ", none offered")
            + (f"; not in the library (an earlier step unsolved?): {', '.join(missing)}" if missing else "")
            + (f"; its old procedure imports {stale!r}, which is not in the library" if stale else ""))
        out = Path(os.path.normpath(out_dir if out_dir is not None else task.output_dir()))
        check_dir(out)
        with OutputLock(out, task.name):
            s = _search(task, domain, seed, display, should_stop, eval_progress, workers)
            if s.record["status"] != "solved" and cur.repair and not (should_stop is not None and should_stop()):
                start = time.perf_counter()
                kept = repair_calls(task, domain, s.program_text, _origins(cur, overrides), seed, cur.verify_seeds,
                                    procedure_name(task), lambda line: log(f"{head}: {line}"))
                for lifted, origin, why in kept:
                    write_procedure(lifted, cur.library, header=f"{lifted.procedure.name}: repair of "
                                    f"{origin_name(lifted)} for {task.name}, {why}\nrepair of: {origin_name(lifted)}"
                                    f"\ncall: {lifted.procedure.name}({', '.join(origin.args)})")
                repair_s = time.perf_counter() - start
                first = s.record
                if kept:  # search the step again, offered the repaired procedures too
                    domain = make(task.env, **task.env_args)
                    task = _with_library(load_step(file, overrides), cur.library, domain)
                    log(f"{head}: {first['status']} in {first['search_time_s']:.1f} s, repaired "
                        f"{', '.join(l.procedure.name for l, _, _ in kept)} in {repair_s:.1f} s; searching again")
                    s = _search(task, domain, seed, display, should_stop, eval_progress, workers)
                s.record["repair"] = {"first_search_s": first["search_time_s"], "first_status": first["status"],
                                      "first_eval_reward": first["eval_reward"], "repair_s": round(repair_s, 4),
                                      "repaired": [l.procedure.name for l, _, _ in kept]}
            prog_path = driver.write_outputs(s, out, annotate=False, overwrite=overwrite).program
        r = s.record
        pname, call, imports = procedure_name(task), "", ()
        if r["status"] == "solved":  # (an unsolved search may have no program at all)
            program = parse(s.program_text)
            imports = program.imports
            lifted = lift(dataclasses.replace(program, imports=()), pname, domain.signature)
            call = f"{pname}({', '.join(lifted.objects)})"
            write_procedure(lifted, cur.library, header=f"{task.name}: lifted from the program PBR synthesized "
                            f"({driver.eval_text(r)})\ncall: {call}", imports=imports)
        log(f"{head}: {r['status']}, {driver.eval_text(r)} in {r['search_time_s']:.1f} s"
            + driver.attempts_text(r) + driver.rounds_text(r)
            + (f"; library gets {call}" if call else "; not added to the library")
            + f"; wrote {prog_path}" + (f" (run it with --lib {cur.library})" if imports else ""))
        results.append(StepResult(task.name, r["status"], call, r["eval_reward"], r))
        if on_result is not None:
            on_result(results[-1])
        if should_stop is not None and should_stop():
            break
    return results
