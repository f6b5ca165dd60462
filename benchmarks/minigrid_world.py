"""Benchmark: CPU time of a MiniGrid skill call (reset, copy and step: the worlds' memos and rewards).

    .venv/bin/python benchmarks/minigrid_world.py [--envs minigrid-findobject,...] [--repeats 5]

Each repeat resets seeds 0..39 three times each (later runs meet the memos of
earlier ones, as the synthesizer's do) and takes 200 fixed random skill calls
(turns and moves mostly, and every other action), a copy every 50.  The median
repeat's CPU time (``time.process_time``, so a busy machine barely moves it) is
quoted per skill call.  The default envs cover MiniGrid's own success, an event
subgoal and a held one.
"""

from __future__ import annotations

import argparse
import random
import statistics
import time

from pbrlang.domains.base import make

ENVS = "minigrid-findobject,minigrid-doorkey-door,minigrid-lockedroom-look"


def episodes(domain, actions: list[int]) -> int:
    calls = 0
    for seed in range(40):
        for _ in range(3):
            world = domain.reset(seed)
            for i, action in enumerate(actions):
                if i % 50 == 49:
                    world = world.copy()
                world.step(action)
                calls += 1
                if world.done:
                    break
    return calls


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--envs", default=ENVS)
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    rng = random.Random(0)
    actions = [rng.choice((0, 1, 2, 2, 2, 2)) if rng.random() < 0.9 else rng.randrange(7) for _ in range(200)]
    for env in a.envs.split(","):
        domain = make(env)
        episodes(domain, actions)  # the seeds' starts cached, as in a search
        times, calls = [], 0
        for _ in range(a.repeats):
            t = time.process_time()
            calls = episodes(domain, actions)
            times.append(time.process_time() - t)
        print(f"{env}: {calls} skill calls per repeat, median {statistics.median(times) / calls * 1e6:.2f} us per call "
              f"over {a.repeats} repeats", flush=True)


if __name__ == "__main__":
    main()
