"""Benchmark: the language fuzzer of tests/test_fuzz.py at a larger count.

    .venv/bin/python benchmarks/fuzz.py --cases 100000 --seed 1 [--show 5]

Mutates the programs of programs/ and tests/data/ and runs each case through
parse -> check -> fmt -> parse -> run (see tests/fuzzing.py).  Prints the
counts (cases, rejected, parsed, formatted, checked, run) and every failure:
an internal error, a formatted program that differs from the original, or a
non-idempotent fmt.  Exit status 1 if there was a failure.  Results are
recorded in results/fuzz/README.md.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.fuzzing import fuzz  # noqa: E402

STAGES = ["cases", "rejected", "parsed", "formatted", "check-rejected", "checked", "run"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--show", type=int, default=5, help="failures to print in full")
    a = ap.parse_args(argv)
    print(f"command: {' '.join(['python', *sys.argv])}")
    print(f"machine: {platform.node()} {platform.machine()} {platform.processor() or ''}, "
          f"Python {platform.python_version()}; date {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC")
    t = time.perf_counter()
    report = fuzz(a.cases, a.seed)
    elapsed = time.perf_counter() - t
    for stage in STAGES:
        print(f"{stage:>15}: {report.counts[stage]}")
    print(f"{'failures':>15}: {len(report.failures)}")
    print(f"{'wall time':>15}: {elapsed:.1f} s")
    for f in report.failures[: a.show]:
        print("\n" + f)
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main())
