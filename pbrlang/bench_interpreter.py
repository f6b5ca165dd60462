"""``pbrlang bench interpreter``: Karel skill calls ("actions") per second on the tasks' programs.

It lives beside the paper's benches so that every page in docs/benchmarks/ is made
the same way: a run writes ``interpreter.json`` and the page, and ``--from`` makes
the page again from recorded results.

For each Karel task, its program in programs/karel/ runs on seeds 0..N-1, on one
core.  Two rates per task, each the median over ``repeats`` runs:

- ``exec``: program execution only (worlds reset beforehand, outside the timer);
- ``episode``: reset + execution, what ``pbrlang run`` and the synthesizer pay.

The reference tree-walking interpreter is timed once on the same episodes.
"""

from __future__ import annotations

import datetime
import json
import platform
import statistics
import time
from pathlib import Path
from typing import Callable

from pbrlang.bench import ROOT, link, malformed, recorded
from pbrlang.domains.base import make
from pbrlang.fileio import write_atomic
from pbrlang.lang.loader import load
from pbrlang.runtime.compiler import CompiledProgram
from pbrlang.runtime.interpreter import Interpreter

TASKS = ("stairclimber", "fourcorners", "topoff", "maze", "cleanhouse", "harvester", "doorkey")
TARGET = 1_000_000
"""Actions per second on one core the runtime is held to (Python Karel executors manage 6k-80k)."""


def bench_task(task: str, seeds: int, repeats: int) -> dict:
    domain = make(f"karel-{task}")
    program = load(ROOT / "programs" / "karel" / f"{task}.pbr").linked()
    compiled = CompiledProgram(program, domain)
    exec_rates, episode_rates = [], []
    steps = 0
    for _ in range(repeats):
        worlds = [domain.reset(s) for s in range(seeds)]
        t0 = time.perf_counter()
        steps = sum(compiled.run(w).steps for w in worlds)
        exec_rates.append(steps / (time.perf_counter() - t0))
        t0 = time.perf_counter()
        n = sum(compiled.run_seed(s).steps for s in range(seeds))
        episode_rates.append(n / (time.perf_counter() - t0))
    worlds = [domain.reset(s) for s in range(seeds)]
    interp = Interpreter(program, domain)
    t0 = time.perf_counter()
    ref_steps = sum(interp.run(w).steps for w in worlds)
    return {
        "task": task,
        "actions": steps,
        "exec_actions_per_s": statistics.median(exec_rates),
        "episode_actions_per_s": statistics.median(episode_rates),
        "reference_actions_per_s": ref_steps / (time.perf_counter() - t0),
    }


def bench_interpreter(tasks: tuple[str, ...], seeds: int, repeats: int, json_path: Path, page: Path,
                      log: Callable[[str], None] = print) -> dict:
    """Time every task, then write the results and the page."""
    rows = []
    for task in tasks:
        rows.append(bench_task(task, seeds, repeats))
        log(f"{task:13s} {rows[-1]['exec_actions_per_s']:,.0f} actions/s")
    data = {"rows": rows, "settings": {"tasks": list(tasks), "episodes": seeds, "repeats": repeats},
            "machine": f"{platform.node()} ({platform.machine()}, CPython {platform.python_version()}, one core)",
            "date": datetime.date.today().isoformat()}
    write_atomic(json_path, json.dumps(data, indent=1) + "\n")
    write_atomic(page, render(str(json_path), data, page.parent))
    return data


def overall(rows: list[dict]) -> float:
    """All tasks' actions over their total execution time."""
    return sum(r["actions"] for r in rows) / sum(r["actions"] / r["exec_actions_per_s"] for r in rows)


def render(path: str, data: dict, page_dir: Path) -> str:
    """The page: the table, the target, what is measured and how it was run."""
    s, rows = data["settings"], data["rows"]
    n = s["episodes"]
    lines = ["# Interpreter speed: Karel actions per second", "",
             f"| task | actions ({n:,} episodes) | exec actions/s | episode actions/s | reference interpreter actions/s |",
             "|---|---:|---:|---:|---:|"]
    lines += [f"| {r['task']} | {r['actions']:,} | {r['exec_actions_per_s']:,.0f} | {r['episode_actions_per_s']:,.0f} | "
              f"{r['reference_actions_per_s']:,.0f} |" for r in rows]
    total = overall(rows)
    lines += [
        f"| **all tasks** | {sum(r['actions'] for r in rows):,} | **{total:,.0f}** | | |",
        "",
        f"Target: at least {TARGET:,} actions (skill calls) per second on one core; existing Python Karel "
        f"executors manage 6,000–80,000. Result: {total / 1e6:.1f} M actions/s over all tasks "
        f"({'met' if total >= TARGET else 'not met'}).",
        "",
        "## What is measured",
        "",
        f"Each task runs its program from `programs/karel/` on seeds 0..{n - 1}, with the compiled fast path that "
        "`pbrlang run`, the evaluator and the synthesizer use. `exec` times program execution only (worlds reset "
        "before the timer); `episode` includes `reset(seed)`; both are the median of "
        f"{s['repeats']} runs. The last column is the reference tree-walking interpreter "
        "(`runtime/interpreter.py`, the definition of the semantics) on the same episodes, timed once.",
        "",
        "How the speed is reached: the world is flat `bytearray`s indexed `r * width + c` with precomputed "
        "direction offsets (no allocation in a step); scores are kept incrementally, so a reward is a "
        "subtraction, never a grid scan; programs compile to Python functions (`runtime/compiler.py`) with "
        "counters in locals and predicates and skills bound as globals. The tree walker spends its time in "
        "`isinstance` dispatch and attribute lookups.",
        "",
        "## How it was run",
        "",
        f"    pbrlang bench interpreter{'' if tuple(s['tasks']) == TASKS else ' --tasks ' + ','.join(s['tasks'])} "
        f"--eval-seeds {n} --trials {s['repeats']} --out DIR",
        "",
        f"Machine: {data.get('machine', '?')}. Date: {data.get('date', '?')}. Results: "
        f"[`{path}`]({link(path, page_dir)}); this page again from them: "
        f"`pbrlang bench interpreter --from {path} --page PAGE`.",
        "",
    ]
    return "\n".join(lines)


def page_from(paths: list[Path], page_dir: Path) -> str:
    """The page made from one recorded results file (no timing runs), for ``page_dir``."""
    if len(paths) != 1:
        raise ValueError("the interpreter page is made from one results file (one --from)")
    data = recorded(paths[0], "interpreter", ("rows",))
    with malformed(paths):
        return render(str(paths[0]), data, page_dir)
