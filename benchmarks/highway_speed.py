"""Benchmark: highway skill calls per second against raw ``env.step``, side by side.

    .venv/bin/python benchmarks/highway_speed.py [--steps 40] [--seeds 3] [--out results/highway/speed.json]

For ``highway`` and ``highway-fast`` with their default settings, the same seeds and
the same random meta-actions run (a) through unmodified highway-env (``gymnasium.make``
of the stock id with the domain's config, ``env.step``) and (b) as the domain's skills,
interleaved per seed so that machine load hits both alike.  A crash starts the next
seed.  It also profiles raw ``env.step`` (cProfile) and reports the share of its time in
the parts the domain removes or replaces: the observation, the reward and info, the
neighbour search and the collision checks.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import platform
import pstats
import random
import time
from pathlib import Path

import gymnasium
import highway_env  # noqa: F401  (registers highway-env's ids)

from pbrlang.domains.base import make
from pbrlang.domains.highway.domain import STOCK
from pbrlang.domains.highway.world import HighwayWorld

PARTS = {  # cProfile entries (file suffix, function) -> what they are
    ("observation.py", "observe"): "Kinematics observation",
    ("abstract.py", "_info"): "reward terms and info",
    ("highway_env.py", "_reward"): "reward terms and info",
    ("road.py", "neighbour_vehicles"): "neighbour search",
    ("objects.py", "handle_collisions"): "collision checks",
}


def _actions(seed: int, n: int) -> list[int]:
    rng = random.Random(seed)
    return [rng.randrange(5) for _ in range(n)]


def _raw(stock: str, config: dict, seed: int, actions: list[int]) -> tuple[int, float]:
    env = gymnasium.make(stock, config=config).unwrapped
    env.reset(seed=seed)
    t = time.perf_counter()
    n = 0
    for a in actions:
        _, _, terminated, _, _ = env.step(a)
        n += 1
        if terminated:
            break
    return n, time.perf_counter() - t


def _skills(domain, seed: int, actions: list[int]) -> tuple[int, float]:
    w: HighwayWorld = domain.reset(seed)
    t = time.perf_counter()
    n = 0
    for a in actions:
        w.step(a)
        n += 1
        if w.done:
            break
    return n, time.perf_counter() - t


def _profile(stock: str, config: dict, steps: int) -> dict[str, float]:
    env = gymnasium.make(stock, config=config).unwrapped
    env.reset(seed=0)
    prof = cProfile.Profile()
    prof.enable()
    for a in _actions(0, steps):
        if env.step(a)[2]:
            env.reset(seed=1)
    prof.disable()
    stats = pstats.Stats(prof).stats
    total = sum(tt for (_, _, _), (_, _, tt, _, _) in stats.items())
    shares: dict[str, float] = {}
    for (file, _, func), (_, _, _, cum, _) in stats.items():
        part = next((p for (f, fn), p in PARTS.items() if file.endswith(f) and func == fn), None)
        if part is not None:
            shares[part] = shares.get(part, 0.0) + cum / total
    return {k: round(v, 3) for k, v in shares.items()}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=40, help="policy steps per seed at most (default 40)")
    p.add_argument("--seeds", type=int, default=3, help="seeds per id (default 3)")
    p.add_argument("--ids", default="highway-fast,highway")
    p.add_argument("--out", default="results/highway/speed.json")
    a = p.parse_args()
    rows = []
    for env_id in a.ids.split(","):
        domain = make(env_id)
        stock = STOCK[env_id]
        raw_n = raw_t = sk_n = sk_t = 0.0
        for seed in range(a.seeds):
            actions = _actions(seed, a.steps)
            n, t = _raw(stock, dict(domain.config), seed, actions)
            raw_n, raw_t = raw_n + n, raw_t + t
            n, t = _skills(domain, seed, actions)
            sk_n, sk_t = sk_n + n, sk_t + t
        row = {"id": env_id, "stock": stock, "steps": int(raw_n), "raw_steps_per_s": round(raw_n / raw_t, 2),
               "skill_calls_per_s": round(sk_n / sk_t, 2), "speedup": round((sk_n / sk_t) / (raw_n / raw_t), 2),
               "raw_profile_shares": _profile(stock, dict(domain.config), min(a.steps, 10))}
        assert raw_n == sk_n, "the same actions must run the same number of steps"
        rows.append(row)
        print(json.dumps(row))
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    data = {"command": "benchmarks/highway_speed.py " + " ".join(f"--{k} {v}" for k, v in vars(a).items()),
            "python": platform.python_version(), "highway_env": _version(), "settings": vars(a), "rows": rows}
    out.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {out}")


def _version() -> str:
    from importlib.metadata import version

    return version("highway-env")


if __name__ == "__main__":
    main()
