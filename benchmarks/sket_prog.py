"""Benchmark: Sket+PBR_Prog on the six Karel tasks with their ground-truth loop sketches.

    .venv/bin/python benchmarks/sket_prog.py [--trials 5] [--tasks ...] [--time-budget 300] [--json OUT]

Each trial is one `pbrlang synth tasks/karel/<task>.toml --seed K` run (K = 0..trials-1:
different training seeds), evaluated on seeds 0..999.  Reported per task: how many
trials reached 1.0 over the 1000 evaluation seeds, and the median (and spread)
of the synthesis time, against paper Table 6 (Sket+PBR_Prog).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
from pathlib import Path

from pbrlang.domains.base import make
from pbrlang.synth import driver
from pbrlang.synth.task import load_task, with_overrides

ROOT = Path(__file__).resolve().parents[1]
TASKS = ["stairclimber", "fourcorners", "topoff", "maze", "cleanhouse", "harvester"]
PAPER_TABLE6 = {"stairclimber": 6.10, "fourcorners": 0.38, "topoff": 0.44, "maze": 51.99, "cleanhouse": 31.13, "harvester": 21.46}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--tasks", nargs="*", default=TASKS)
    ap.add_argument("--time-budget", type=float, default=300.0)
    ap.add_argument("--lambda", dest="lam", type=float)
    ap.add_argument("--json", metavar="OUT")
    a = ap.parse_args()
    rows = []
    for name in a.tasks:
        task = with_overrides(load_task(ROOT / "tasks" / "karel" / f"{name}.toml"), time_budget_s=a.time_budget, lam=a.lam)
        domain = make(task.env, **task.env_args)
        trials = []
        for seed in range(a.trials):
            s = driver.synthesize(task, domain, task.sketch, seed)
            r = s.record
            trials.append({k: r[k] for k in ("seed", "status", "search_time_s", "wall_time_s", "candidates", "train_reward", "eval_reward", "program")})
            print(f"{name} seed {seed}: {r['status']} eval {r['eval_reward']:.3f} in {r['search_time_s']:.2f} s ({r['candidates']} candidates)", flush=True)
        times = [t["search_time_s"] for t in trials]
        solved = [t for t in trials if t["eval_reward"] >= 1.0 - 1e-9]
        rows.append({
            "task": name,
            "lambda": task.lam,
            "trials": trials,
            "solved": len(solved),
            "median_time_s": statistics.median(times),
            "min_time_s": min(times),
            "max_time_s": max(times),
            "paper_s": PAPER_TABLE6[name],
        })
    print(f"\n# Sket+PBR_Prog, {a.trials} trials per task, CPython {platform.python_version()}, one core\n")
    print("| task | lambda | trials at 1.0 (1000 eval seeds) | median time (s) | min-max (s) | paper Table 6 (s) |")
    print("|---|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['task']} | {r['lambda']} | {r['solved']}/{a.trials} | {r['median_time_s']:.2f} | "
              f"{r['min_time_s']:.2f}-{r['max_time_s']:.2f} | {r['paper_s']} |")
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
