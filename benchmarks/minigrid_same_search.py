"""Check: MiniGrid searches give the same programs and candidate counts as a recorded run.

    .venv/bin/python benchmarks/minigrid_same_search.py --out results/minigrid-split/after.json \
        [--compare results/minigrid-split/before.json] [--only findobject,doorkey-key]

A refactoring of the MiniGrid domain must not change a search.  This runs
``pbrlang synth`` on every MiniGrid task file (run seed 0, one worker, the first
15,000 candidates at most, 100 evaluation seeds), steps that name ``procedures``
offered the fixed library in ``results/minigrid-split/lib``, and records each
search's program, status, candidates, evaluations, simulator steps and rewards.
With ``--compare`` it exits 1 unless every recorded field but the times equals
the earlier record's.  About 5 minutes on one free core.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "tasks" / "minigrid"
LIB = ROOT / "results" / "minigrid-split" / "lib"
MAX_CANDIDATES = 15000
EVAL_SEEDS = 100
KEPT = ("status", "candidates", "evaluations", "pruned", "simulator_steps", "seeds_solved",
        "train_reward", "eval_reward", "eval_success_rate", "eval_raw_reward", "program")
"""The fields of a synthesis record that must not change (times may)."""


def task_files() -> list[Path]:
    """Every MiniGrid task file that is one search (not a curriculum)."""
    return [p for p in sorted(TASKS.glob("*.toml")) if "curriculum" not in tomllib.loads(p.read_text())]


def search(task: Path, out: Path) -> dict:
    cmd = [sys.executable, "-m", "pbrlang.cli", "synth", str(task), "--seed", "0", "--workers", "1", "--json",
           "--max-candidates", str(MAX_CANDIDATES), "--eval-seeds", str(EVAL_SEEDS), "--out", str(out)]
    if tomllib.loads(task.read_text()).get("procedures"):
        cmd += ["--lib", str(LIB)]
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    try:  # an unsolved search (candidates spent) still prints its record
        record = json.loads(done.stdout)
    except json.JSONDecodeError:
        sys.exit(f"{task.name}: exit {done.returncode}\n{done.stderr}")
    kept = {k: record.get(k) for k in KEPT}
    kept["wall_s"] = round(time.perf_counter() - start, 2)
    return kept


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="write the records here (JSON)")
    ap.add_argument("--compare", type=Path, help="an earlier record that every search must match")
    ap.add_argument("--only", help="comma-separated task names (default: every MiniGrid task file)")
    args = ap.parse_args()
    files = task_files()
    if args.only:
        files = [p for p in files if p.stem in args.only.split(",")]
    records = {}
    with tempfile.TemporaryDirectory() as tmp:
        for task in files:
            records[task.stem] = r = search(task, Path(tmp))
            print(f"{task.stem}: {r['status']}, {r['candidates']} candidates, train {r['train_reward']}, "
                  f"eval {r['eval_reward']}, {r['wall_s']} s", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(records, indent=1) + "\n")
    if args.compare:
        before = json.loads(args.compare.read_text())
        differ = [name for name, r in records.items()
                  if {k: r[k] for k in KEPT} != {k: before.get(name, {}).get(k) for k in KEPT}]
        print(f"{len(records) - len(differ)} of {len(records)} searches as recorded"
              + (f"; different: {', '.join(differ)}" if differ else ""))
        sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
