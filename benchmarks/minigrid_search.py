"""Benchmark: seconds of fixed MiniGrid searches (PBR on LockedRoom curriculum steps).

    .venv/bin/python benchmarks/minigrid_search.py [--repeats 3] [--json OUT]

Each case is ``pbrlang synth`` on a shipped task file with a fixed run seed (and a
candidate limit), so every repeat makes the same search, candidate for candidate:
the spread is the machine's.  Reported: the median of the search seconds over the
repeats, the median CPU seconds of the whole ``pbrlang synth`` process and its
workers (start-up and evaluation included; a busy machine moves it far less than
the wall-clock seconds), and the candidates (which must not change with a speed-up).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = [
    # name, task file, extra arguments
    ("find, run seed 0, 2 workers", "tasks/minigrid/lockedroom-find.toml", ["--workers", "2"]),
    ("leave, run seed 0, first 60k candidates, 1 worker", "tasks/minigrid/lockedroom-leave.toml",
     ["--workers", "1", "--max-candidates", "60000"]),
]


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_case(task: str, extra: list[str], out: Path) -> dict:
    cmd = [sys.executable, "-m", "pbrlang.cli", "synth", str(ROOT / task), "--seed", "0", "--json",
           "--eval-seeds", "10", "--out", str(out), *extra]
    cpu = _children_cpu()
    done = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=ROOT)
    record = json.loads(done.stdout)
    record["cpu_s"] = _children_cpu() - cpu
    return record


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", type=Path, help="write the results here too")
    args = ap.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, task, extra in CASES:
            times, cpus, candidates = [], [], set()
            for _ in range(args.repeats):
                record = run_case(task, extra, Path(tmp))
                times.append(record["search_time_s"])
                cpus.append(record["cpu_s"])
                candidates.add(record["candidates"])
            results.append({"case": name, "median_s": round(statistics.median(times), 2),
                            "times_s": [round(t, 2) for t in times], "median_cpu_s": round(statistics.median(cpus), 2),
                            "candidates": sorted(candidates)})
            print(f"{name}: median {statistics.median(times):.2f} s of {[round(t, 2) for t in times]}, "
                  f"CPU {statistics.median(cpus):.2f} s of {[round(t, 2) for t in cpus]}, "
                  f"candidates {sorted(candidates)}", flush=True)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
