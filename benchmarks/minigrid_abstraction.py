"""Benchmark: CPU time of one MiniGrid abstraction (alpha) call, the synthesizer's most frequent look.

    .venv/bin/python benchmarks/minigrid_abstraction.py [--env minigrid-lockedroom] [--repeats 5]

The states are fixed: 50 random steps (turns and moves) from each of seeds 0..39,
every state kept.  Each repeat calls alpha 50 times on each state; the median
repeat's CPU time (``time.process_time``, so a busy machine barely moves it) is
quoted per call.  Results are recorded in docs/benchmarks/minigrid.md.
"""

from __future__ import annotations

import argparse
import random
import statistics
import time

from pbrlang.domains.base import make


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="minigrid-lockedroom")
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    domain = make(a.env)
    alpha = domain.abstraction()
    rng = random.Random(0)
    states = []
    for seed in range(40):
        world = domain.reset(seed)
        for _ in range(50):
            world.step(rng.choice((0, 1, 2, 2, 2)))  # MiniGrid's left, right and forward
            states.append(world.copy())
    times = []
    for _ in range(a.repeats):
        t = time.process_time()
        for _ in range(50):
            for world in states:
                alpha(world)
        times.append(time.process_time() - t)
    calls = 50 * len(states)
    print(f"{a.env}: {calls} alpha calls per repeat, median {statistics.median(times) / calls * 1e6:.2f} us per call "
          f"over {a.repeats} repeats")


if __name__ == "__main__":
    main()
