"""Check: Karel searches and evaluations give the same results as a recorded run.

    .venv/bin/python benchmarks/karel_same_search.py --out results/karel-split/after.json \
        [--compare results/karel-split/before.json] [--only harvester,maze]

A refactoring of the Karel domain must not change a search or a reward.  This
runs ``pbrlang synth`` on the six LEAPS task files (run seed 0, one worker, at
most 20,000 candidates, 200 evaluation seeds), three of them again with
``--no-sketch`` (PBR_Sket's MCTS, 4,000 candidates), and ``pbrlang run`` on every
program under ``programs/karel/`` on seeds 0..199, some also with env args that
change the generators.  It records each search's program, status, candidates,
evaluations, simulator steps and rewards, and each evaluation's summary and a
digest of its per-seed rewards, steps and statuses.  With ``--compare`` it exits 1 unless every recorded field but the
times equals the earlier record's.  About 5 minutes on one free core.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "tasks" / "karel"
PROGRAMS = ROOT / "programs" / "karel"
SEARCHES = ("stairclimber", "fourcorners", "topoff", "maze", "cleanhouse", "harvester")
NO_SKETCH = ("fourcorners", "maze", "harvester")
MAX_CANDIDATES = {"sketch": 20000, "no-sketch": 4000}
EVAL_SEEDS = 200
RUN_SEEDS = 200
ENV_ARG_RUNS = {
    "harvester": ("size=12", "marker_prob=0.5"),
    "maze": ("size=12", "maze_algorithm=backtracker"),
    "topoff": ("size=9", "marker_prob=0.5"),
    "stairclimber": ("size=20",),
    "fourcorners": ("height=6", "width=10", "blocked_move=turn_around"),
}
"""Programs also run with these env args (sizes and generator settings)."""
KEPT_SEARCH = ("status", "candidates", "evaluations", "pruned", "simulator_steps", "seeds_solved",
               "train_reward", "eval_reward", "eval_success_rate", "program")
KEPT_RUN = ("episodes", "mean_reward", "std_reward", "success_rate", "total_steps", "statuses")
"""The fields of a record that must not change (times may)."""


def _json(cmd: list[str], name: str) -> dict:
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    try:  # an unsolved search (exit 3) still prints its record
        return json.loads(done.stdout)
    except json.JSONDecodeError:
        sys.exit(f"{name}: exit {done.returncode}\n{done.stderr}")


def search(task: str, mode: str, out: Path) -> dict:
    cmd = [sys.executable, "-m", "pbrlang.cli", "synth", str(TASKS / f"{task}.toml"), "--seed", "0",
           "--workers", "1", "--json", "--max-candidates", str(MAX_CANDIDATES[mode]),
           "--time-budget", "3600", "--eval-seeds", str(EVAL_SEEDS), "--out", str(out / mode)]
    if mode == "no-sketch":
        cmd.append("--no-sketch")
    return {k: _json(cmd, f"{task} {mode}").get(k) for k in KEPT_SEARCH}


def run(program: Path, env_args: tuple[str, ...]) -> dict:
    task = program.stem.split("_")[-1]
    cmd = [sys.executable, "-m", "pbrlang.cli", "run", str(program), "--env", f"karel-{task}",
           "--seeds", str(RUN_SEEDS), "--json"]
    for arg in env_args:
        cmd += ["--env-arg", arg]
    record = _json(cmd, str(program))
    kept = {k: record.get(k) for k in KEPT_RUN}
    episodes = json.dumps(record["per_episode"], sort_keys=True).encode()
    kept["per_episode_sha256"] = hashlib.sha256(episodes).hexdigest()
    return kept


def jobs(only: set[str] | None) -> list[tuple[str, object]]:
    """(record name, thunk) for every search and evaluation, in a fixed order."""
    out: list[tuple[str, object]] = []
    for task in SEARCHES:
        out.append((f"synth {task}", lambda tmp, t=task: search(t, "sketch", tmp)))
        if task in NO_SKETCH:
            out.append((f"synth {task} --no-sketch", lambda tmp, t=task: search(t, "no-sketch", tmp)))
    for prog in sorted(PROGRAMS.rglob("*.pbr")):
        rel = prog.relative_to(ROOT)
        task = prog.stem.split("_")[-1]
        out.append((f"run {rel}", lambda tmp, p=prog: run(p, ())))
        if task in ENV_ARG_RUNS:
            args = ENV_ARG_RUNS[task]
            out.append((f"run {rel} {' '.join(args)}", lambda tmp, p=prog, a=args: run(p, a)))
    return [(name, f) for name, f in out if only is None or any(t in name for t in only)]


def summary(name: str, r: dict) -> str:
    if name.startswith("synth"):
        return f"{r['status']}, {r['candidates']} candidates, train {r['train_reward']}, eval {r['eval_reward']}"
    return f"{r['episodes']} episodes, mean {r['mean_reward']}, success {r['success_rate']}, {r['total_steps']} steps"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="write the records here (JSON)")
    ap.add_argument("--compare", type=Path, help="an earlier record that every result must match")
    ap.add_argument("--only", help="comma-separated task names (default: all)")
    args = ap.parse_args()
    records = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, thunk in jobs(set(args.only.split(",")) if args.only else None):
            start = time.perf_counter()
            records[name] = r = thunk(Path(tmp))
            print(f"{name}: {summary(name, r)}, {time.perf_counter() - start:.1f} s", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(records, indent=1) + "\n")
    if args.compare:
        before = json.loads(args.compare.read_text())
        differ = [name for name, r in records.items() if r != before.get(name)]
        print(f"{len(records) - len(differ)} of {len(records)} results as recorded"
              + (f"; different: {', '.join(differ)}" if differ else ""))
        sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
