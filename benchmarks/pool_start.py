"""Benchmark: what a worker pool's start method costs (fork, forkserver, spawn).

    .venv/bin/python benchmarks/pool_start.py [--workers 2] [--repeats 3] [--env karel-harvester ...]

For each start method and domain, each repeat runs in a fresh Python process (so a
forkserver starts its server as it would in a ``pbrlang`` run) and times:

- ``first``: from creating a ``PoolEvaluator`` pool to the first chunk's result (worker
  start, imports, rebuilding the domain from its id and env args, one episode);
- ``second``: a second evaluation on a fresh pool in the same process (a forkserver's
  server is running by then).

``PoolLeaves`` and ``PoolAttempts`` start their workers the same way.

Numbers are medians over ``--repeats``, in seconds, and depend on the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROGRAM = "while (frontIsClear()) { move(); }"


def _one(env: str, workers: int) -> dict:
    """One measurement in this process (the start method comes from the environment)."""
    from pbrlang.domains.base import make
    from pbrlang.lang.parser import parse
    from pbrlang.parallel import PoolEvaluator, start_method

    domain = make(env)
    program = parse(PROGRAM)
    seeds = range(workers)  # one chunk, one episode, per worker
    times: dict = {"method": start_method()}
    for name in ("first", "second"):
        t = time.perf_counter()
        PoolEvaluator(workers, min_seeds=1).evaluate(program, domain, seeds)
        times[name] = time.perf_counter() - t
    return times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--env", action="append", default=None, help="domain ids (default karel-harvester, minigrid-doorkey)")
    ap.add_argument("--methods", default="fork,forkserver,spawn")
    ap.add_argument("--json", metavar="OUT")
    ap.add_argument("--child", nargs=2, metavar=("ENV", "WORKERS"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        print(json.dumps(_one(a.child[0], int(a.child[1]))))
        return
    rows = []
    for env in a.env or ["karel-harvester", "minigrid-doorkey"]:
        for method in a.methods.split(","):
            runs = []
            for _ in range(a.repeats):
                out = subprocess.run(
                    [sys.executable, __file__, "--child", env, str(a.workers)],
                    env={**os.environ, "PBRLANG_START_METHOD": method},
                    capture_output=True, text=True, check=True, cwd=ROOT,
                )
                runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
            row = {"env": env, "method": method, "workers": a.workers}
            assert all(r["method"] == method for r in runs)
            for key in ("first", "second"):
                if key in runs[0]:
                    row[key] = statistics.median(r[key] for r in runs)
            rows.append(row)
            print(f"{env:18} {method:10} " + "  ".join(
                f"{k} {row[k]:.3f} s" for k in ("first", "second")), flush=True)
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
