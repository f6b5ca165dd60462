"""Benchmark: Karel skill calls ("actions") per second on the tasks' reference programs.

    .venv/bin/python benchmarks/interpreter_speed.py [--seeds 1000] [--repeats 5] [--json OUT]

For each Karel task, its program in programs/karel/ runs on seeds 0..N-1.  Two
rates per task, each the median over ``--repeats`` runs on one core:

- ``exec``: program execution only (worlds reset beforehand, outside the timer);
- ``episode``: reset + execution, what ``pbrlang run`` and the synthesizer pay.

The reference tree-walking interpreter is timed once on the same episodes for
comparison.  Results are recorded in docs/benchmarks/interpreter.md.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

from pbrlang.domains.base import make
from pbrlang.lang.loader import load
from pbrlang.runtime.compiler import CompiledProgram
from pbrlang.runtime.interpreter import Interpreter

ROOT = Path(__file__).resolve().parents[1]
TASKS = ["stairclimber", "fourcorners", "topoff", "maze", "cleanhouse", "harvester", "doorkey"]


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
    ref_rate = ref_steps / (time.perf_counter() - t0)
    return {
        "task": task,
        "episodes": seeds,
        "actions_per_run": steps,
        "exec_actions_per_s": statistics.median(exec_rates),
        "episode_actions_per_s": statistics.median(episode_rates),
        "reference_actions_per_s": ref_rate,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--tasks", nargs="*", default=TASKS)
    ap.add_argument("--json", metavar="OUT", help="also write the results as JSON")
    a = ap.parse_args()
    rows = [bench_task(t, a.seeds, a.repeats) for t in a.tasks]
    print(f"# {platform.python_implementation()} {platform.python_version()} on {platform.machine()}, one core")
    print(f"| task | actions ({a.seeds} episodes) | exec actions/s | episode actions/s | reference interpreter actions/s |")
    print("|---|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['task']} | {r['actions_per_run']:,} | {r['exec_actions_per_s']:,.0f} | "
            f"{r['episode_actions_per_s']:,.0f} | {r['reference_actions_per_s']:,.0f} |"
        )
    total = sum(r["actions_per_run"] for r in rows)
    overall = total / sum(r["actions_per_run"] / r["exec_actions_per_s"] for r in rows)
    print(f"\nall tasks together: {overall:,.0f} actions/s (exec), median of {a.repeats} runs per task")
    if a.json:
        Path(a.json).write_text(json.dumps({"rows": rows, "overall_exec_actions_per_s": overall}, indent=2))


if __name__ == "__main__":
    main()
