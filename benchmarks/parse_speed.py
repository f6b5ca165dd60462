"""Benchmark: parsing speed (bytes/s) and memory of pbrlang.lang.parser.parse on large programs.

    .venv/bin/python benchmarks/parse_speed.py [--sizes 10000,100000,1000000] [--repeats 5]

Two kinds of generated program, each at every size (bytes):

- ``flat``: ``move();`` lines, the worst case for per-statement overhead;
- ``mixed``: the Karel programs' shape repeated: loops, conditionals,
  conditions with ``not``/``and``, comments and blank lines.

Each parse runs in a fresh subprocess (so its peak memory, ru_maxrss, is its
own); wall and CPU time are medians of ``--repeats`` runs, and the rate is
bytes per CPU second (on a shared machine the wall time mostly measures the load).  The file-size limit of
docs/language.md (``MAX_SOURCE_BYTES``) is chosen from these numbers; results
are recorded in results/parse_speed/README.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
from datetime import datetime, timezone

MIXED = """\
// sweep a row, picking markers
while (frontIsClear() and not present(marker)) {
    if (present(marker)) {
        pickUp(marker);
    } else if (leftIsClear()) {
        turnLeft();
    } else {
        move();  // one step
    }
}

"""

CHILD = r"""
import json, resource, sys, time
from pbrlang.lang.parser import parse, _lark
kind, size = sys.argv[1], int(sys.argv[2])
unit = {"flat": "move();\n", "mixed": MIXED}[kind]
src = unit * max(1, size // len(unit))
_lark()
t, c = time.perf_counter(), time.process_time()
parse(src)
dt, cpu = time.perf_counter() - t, time.process_time() - c
print(json.dumps({"bytes": len(src.encode()), "seconds": dt, "cpu": cpu,
                  "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def measure(kind: str, size: int) -> dict:
    code = f"MIXED = {MIXED!r}\n" + CHILD
    out = subprocess.run([sys.executable, "-c", code, kind, str(size)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10000,100000,1000000")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args(argv)
    print(f"command: {' '.join(['python', *sys.argv])}")
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores, "
          f"load {os.getloadavg()[0]:.1f}, Python {platform.python_version()}; "
          f"date {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC")
    print(f"{'program':<8} {'bytes':>10} {'wall s':>8} {'cpu s':>8} {'KB/s cpu':>9} {'peak MB':>8}")
    for kind in ("flat", "mixed"):
        for size in [int(s) for s in a.sizes.split(",")]:
            runs = [measure(kind, size) for _ in range(a.repeats)]
            wall = statistics.median(r["seconds"] for r in runs)
            cpu = statistics.median(r["cpu"] for r in runs)
            b = runs[0]["bytes"]
            peak = max(r["maxrss_mb"] for r in runs)
            print(f"{kind:<8} {b:>10} {wall:>8.3f} {cpu:>8.3f} {b / cpu / 1e3:>9.0f} {peak:>8.0f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
