"""Benchmark: what hand-written highway programs earn, per traffic setting and reward reading.

    .venv/bin/python benchmarks/highway_ceiling.py [--seeds 200] [--workers 2] [--out results/highway/ceiling.json]

Table 3's 19 is a target for PBR's program; this measures how far the DSL's own
predicates and skills can drive at all, with programs a person writes
(``benchmarks/highway_hand/*.pbr``), on the same evaluation seeds (0..S-1) as the bench:

* settings: ``highway-fast`` with highway-fast-v0's traffic (3 lanes, 20 vehicles; the
  bench's), and with highway-v0's (4 lanes, 50 vehicles), the paper's reference setting,
  at highway-fast's 5 simulation frames a step;
* rewards: ``rightmost`` (the paper's text: 1 a step in the right-most lane at the top
  speed set-point, at most 50) and ``highway-env`` (highway-env's own reward terms,
  unnormalized, at most 25; -1 on a collision).

Each (program, setting) runs once, scored with highway-env's reward; the paper's
text's reward is the episode's ``rightmost_top_steps`` (the domain counts it under
either reward, on the same trajectories).  ``pbrlang bench highway --from
results/highway/highway.json --from THIS.json`` puts the
table on the page.
"""

from __future__ import annotations

import argparse
import datetime
import importlib.metadata
import json
import platform
import statistics
import time
from pathlib import Path

from pbrlang.domains.base import make
from pbrlang.lang.loader import load
from pbrlang.parallel import evaluator

ROOT = Path(__file__).resolve().parents[1]
PROGRAMS = sorted((ROOT / "benchmarks" / "highway_hand").glob("*.pbr"))
SETTINGS = {
    "highway-fast-v0 traffic (3 lanes, 20 vehicles)": {},
    "highway-v0 traffic (4 lanes, 50 vehicles)": {"lanes": 4, "vehicles": 50},
}


def measure(seeds: int, workers: int, log=print) -> list[dict]:
    rows = []
    ev = evaluator(workers)
    for path in PROGRAMS:
        program = load(str(path)).linked()
        for setting, args in SETTINGS.items():
            row = {"program": str(path.relative_to(ROOT)), "setting": setting, "env": "highway-fast",
                   "env_args": args, "seeds": seeds}
            domain = make("highway-fast", **args, reward="highway-env")
            t = time.perf_counter()
            episodes = ev.evaluate(program, domain, range(seeds)).episodes
            wall = round(time.perf_counter() - t, 1)
            for reward, scores in (("rightmost", [e.extras["rightmost_top_steps"] for e in episodes]),
                                   ("highway-env", [e.reward for e in episodes])):
                row[reward] = {"mean": statistics.fmean(scores), "std": statistics.pstdev(scores)}
            row["crash_rate"] = statistics.fmean(e.extras["crashed"] for e in episodes)
            row["wall_s"] = wall
            log(f"{path.name} | {setting}: {row['rightmost']['mean']:.2f} of 50, highway-env's "
                f"{row['highway-env']['mean']:.2f} of 25 (crash {row['crash_rate']:.1%}, {wall} s)")
            rows.append(row)
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=200)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, default=ROOT / "results" / "highway" / "ceiling.json")
    a = p.parse_args()
    rows = measure(a.seeds, a.workers)
    data = {"kind": "ceiling", "rows": rows, "settings": {"seeds": a.seeds, "workers": a.workers},
            "command": f"benchmarks/highway_ceiling.py --seeds {a.seeds} --workers {a.workers}",
            "highway_env": importlib.metadata.version("highway-env"),
            "machine": f"{platform.node()} ({platform.machine()}, CPython {platform.python_version()})",
            "date": datetime.date.today().isoformat()}
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
