"""Collect one ``pbrlang synth tasks/minigrid/curriculum.toml`` run into a JSON: per step its status,
reward over the evaluation seeds and shortfall from 1.0, search time alone and with the steps its
program calls, and the program; the run's log without its progress lines.

Usage, from the repository root: ``python results/minigrid-honest/collect.py RUN_DIR OUT.json RUN_SEED``
(RUN_DIR: the run's output directory, holding the step records, ``lib/``, ``run.log`` and ``started``).
"""

import json
import re
import sys
from pathlib import Path

from pbrlang.synth.curriculum import load_curriculum
from pbrlang.synth.task import load_task

IMPORT = re.compile(r'^import "(\w+)";', re.M)


def called(lib: Path, name: str, seen: set[str]) -> set[str]:
    """The library procedures ``name``'s procedure calls, directly or not."""
    file = lib / f"{name}.pbr"
    for dep in IMPORT.findall(file.read_text()) if file.exists() else ():
        if dep not in seen:
            seen.add(dep)
            called(lib, dep, seen)
    return seen


def step(run: Path, task, times: dict[str, float]) -> dict:
    record = run / f"{task.name}.json"
    if not record.exists():
        return {"task": task.name, "env": task.env, "env_args": task.env_args, "status": "not reached"}
    r = json.loads(record.read_text())
    program = run / f"{task.name}.pbr"
    calls = sorted(called(run / "lib", task.name, set())) if r["status"] == "solved" else []
    times[task.name] = r["search_time_s"]
    return {
        "task": task.name, "env": task.env, "env_args": task.env_args, "offered": list(task.procedures or ()),
        "status": r["status"], "eval_reward": r["eval_reward"], "eval_seeds": r.get("eval_seeds"),
        "eval_raw_reward": r.get("eval_raw_reward"),
        "misses_by": None if r["eval_reward"] is None else round(1.0 - r["eval_reward"], 4),
        "train_reward": r.get("train_reward"), "search_time_s": r["search_time_s"],
        "time_with_called_steps_s": round(r["search_time_s"] + sum(times.get(d, 0.0) for d in calls), 1),
        "calls": calls, "candidates": r.get("candidates"), "attempts": r.get("attempts"),
        "program": program.read_text() if program.exists() else None,
    }


def main(run: Path, out: Path, seed: int) -> None:
    times: dict[str, float] = {}
    steps = [step(run, load_task(f), times) for f in load_curriculum("tasks/minigrid/curriculum.toml").tasks]
    log = [line for line in (run / "run.log").read_text().splitlines() if "PBR, best reward" not in line]
    out.write_text(json.dumps({
        "command": f"pbrlang synth tasks/minigrid/curriculum.toml --seed {seed} --workers 1", "run_seed": seed,
        "started": (run / "started").read_text().strip(), "steps": steps, "log": log}, indent=1) + "\n")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]))
