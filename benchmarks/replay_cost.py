"""Benchmark: what EVAL pays when worlds cannot copy and are replayed from reset.

    .venv/bin/python benchmarks/replay_cost.py [--tasks fourcorners harvester ...] [--candidates 2000] [--repeats 3]

EVAL resumes each child program's run from the state its parent's run reached
(complete.py, ``ParentRuns``), which needs ``World.copy()``.  A domain whose
worlds cannot copy (``copyable = False``) gets the same state by replaying the
parent's skill calls from ``reset(seed)``.  For each Karel task this runs the
same PBR_Prog search both ways (Karel's worlds made non-copyable for the second)
and reports the search time (median of ``--repeats``), the skill calls replayed,
and that both searches agree (program, candidates and simulator steps).
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from pathlib import Path

from pbrlang.domains.base import make
from pbrlang.domains.karel.world import KarelWorld
from pbrlang.synth import complete, driver, rules
from pbrlang.synth.task import load_task

ROOT = Path(__file__).resolve().parents[1]


def search(task_name: str, candidates: int) -> tuple[float, tuple]:
    task = load_task(ROOT / "tasks" / "karel" / f"{task_name}.toml")
    domain = make(task.env)
    s = complete.PBRProg(domain, driver.sketch_program(task.sketch, domain), driver.configure(task, domain, 0))
    t0 = time.perf_counter()
    res = s.run(max_candidates=candidates)
    return time.perf_counter() - t0, (res.status, res.program, s.stats.candidates, s.stats.steps)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tasks", nargs="*", default=["fourcorners", "topoff", "harvester", "cleanhouse"])
    ap.add_argument("--candidates", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    replayed = [0]
    resume = rules.resume_plain

    def counting(program, chain, stopped, *args, **kw):
        if stopped.log is not None:
            replayed[0] += len(stopped.log)
        return resume(program, chain, stopped, *args, **kw)

    complete.resume_plain = counting
    print(f"# {platform.python_implementation()} {platform.python_version()} on {platform.machine()}, one core, "
          f"at most {a.candidates} candidates, median of {a.repeats}")
    print("| task | candidates | copy: search s | replay: search s | replay / copy | skill calls replayed "
          "| same result |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for name in a.tasks:
        times = {True: [], False: []}
        results = {}
        for _ in range(a.repeats):
            for copyable in (True, False):
                KarelWorld.copyable = copyable
                replayed[0] = 0
                t, results[copyable] = search(name, a.candidates)
                times[copyable].append(t)
        KarelWorld.copyable = True
        copy_s, replay_s = statistics.median(times[True]), statistics.median(times[False])
        print(f"| {name} | {results[True][2]} | {copy_s:.2f} | {replay_s:.2f} | {replay_s / copy_s:.2f} | "
              f"{replayed[0]:,} | {'yes' if results[True] == results[False] else 'NO'} |")


if __name__ == "__main__":
    main()
