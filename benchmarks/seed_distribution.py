"""How much a search's cost depends on the draw of its training seeds.

For each Karel task, full PBR (``pbrlang synth tasks/karel/T.toml --no-sketch``) at run
seeds 0..9, one worker, a time budget per run, each run a fresh ``pbrlang synth``
process as a user runs it.  Per run it records the status, candidates, search and
wall time, training and evaluation rewards, the validation rounds, the program, and
that program's mean reward on 100x100 worlds.  Per task it summarizes the
distribution of candidates-to-solve: median and 90th percentile (nearest rank; an
unsolved run counts as more than any solved one) and the unsolved count.

    python benchmarks/seed_distribution.py --label before            # runs, JSON, page
    python benchmarks/seed_distribution.py --from results/seed-robustness/X.json --page results/seed-robustness/distributions.md

The JSON is written after every run and the script skips the runs it already has,
so an interrupted measurement resumes where it stopped.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TASKS = ("stairclimber", "fourcorners", "topoff", "maze", "cleanhouse", "harvester", "doorkey")
LARGE_SEEDS = {"stairclimber": 200, "fourcorners": 200, "topoff": 200, "maze": 50, "harvester": 20}
"""Seeds of the 100x100 check per task (fewer for the slow ones; CleanHouse and DoorKey
have no size setting)."""
KEEP = ("status", "candidates", "search_time_s", "wall_time_s", "train_reward", "eval_reward", "eval_seeds",
        "validation_seeds", "rounds", "attempts", "sketch_found", "program")


def synth(task: str, seed: int, budget: float, extra: list[str], tasks: Path) -> dict:
    """One ``pbrlang synth`` run in a fresh process; its record and exit status."""
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "pbrlang", "synth", str(tasks / f"{task}.toml"),
               "--no-sketch", "--seed", str(seed), "--workers", "1", "--time-budget", f"{budget:g}",
               "--out", out, "--json", *extra]
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        if p.returncode not in (0, 3):
            raise RuntimeError(f"{' '.join(cmd)}: exit {p.returncode}\n{p.stderr}")
        record = json.loads(p.stdout)
    return {**{k: record.get(k) for k in KEEP}, "exit": p.returncode}


def large_reward(task: str, program: str) -> tuple[float | None, int]:
    """The program's mean reward over 100x100 worlds (None where the task has no size)."""
    n = LARGE_SEEDS.get(task)
    if n is None:
        return None, 0
    from pbrlang.domains.base import make
    from pbrlang.lang.parser import parse
    from pbrlang.parallel import evaluator
    from pbrlang.runtime.outcome import Budget

    ev = evaluator(1).evaluate(parse(program), make(f"karel-{task}", size=100), range(n), Budget())
    return ev.mean_reward, n


def _shown(path: Path) -> str:
    """A path as the page shows it: relative to the repository where it is inside it."""
    path = path.resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def nearest_rank(values: list[float], p: float) -> float:
    ordered = sorted(values)
    return ordered[max(0, math.ceil(p * len(ordered)) - 1)]


def summary(runs: list[dict]) -> dict:
    """Median and 90th percentile of candidates and search time to solve (unsolved: inf)."""
    solved = [r for r in runs if r["status"] == "solved"]
    cands = [r["candidates"] if r["status"] == "solved" else math.inf for r in runs]
    times = [r["search_time_s"] if r["status"] == "solved" else math.inf for r in runs]
    large = [r["large_reward"] for r in runs if r.get("large_reward") is not None]
    return {
        "runs": len(runs), "unsolved": len(runs) - len(solved),
        "overfit": sum(r["status"] == "overfit" for r in runs),
        "searched_again": sum(len(r.get("rounds") or ()) > 1 for r in runs),
        "median_candidates": nearest_rank(cands, 0.5), "p90_candidates": nearest_rank(cands, 0.9),
        "median_time_s": nearest_rank(times, 0.5), "p90_time_s": nearest_rank(times, 0.9),
        "min_eval_reward": min(r["eval_reward"] for r in runs),
        "min_large_reward": min(large) if large else None,
    }


def meets_target(s: dict) -> bool:
    """The issue's target: no unsolved run, and p90 within 3x the median (or under 1 s)."""
    if s["unsolved"]:
        return False
    return s["p90_candidates"] <= 3 * s["median_candidates"] or s["p90_time_s"] < 1.0


def _num(x: float, fmt: str) -> str:
    return "unsolved" if x == math.inf else format(x, fmt)


def table(data: dict) -> list[str]:
    """One results file's summary table and its runs, candidates per run seed."""
    m = data["meta"]
    head = ["task", "budget (s)", "median candidates", "p90 candidates", "p90 / median", "median time (s)",
            "p90 time (s)", "unsolved", "searched again", "min eval reward", "min 100×100 reward", "target met"]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for task, runs in data["runs"].items():
        s = summary(list(runs.values()))
        ratio = s["p90_candidates"] / s["median_candidates"] if s["median_candidates"] not in (0, math.inf) else math.inf
        large = "-" if s["min_large_reward"] is None else f"{s['min_large_reward']:.3f}"
        budgets = "/".join(sorted({f"{r.get('budget_s', m['budget']):g}" for r in runs.values()}))
        lines.append(f"| {task} | {budgets} | {_num(s['median_candidates'], ',.0f')} | "
                     f"{_num(s['p90_candidates'], ',.0f')} | {_num(ratio, '.1f')} | {_num(s['median_time_s'], '.2f')} | "
                     f"{_num(s['p90_time_s'], '.2f')} | {s['unsolved']}/{s['runs']} | {s['searched_again']} | "
                     f"{s['min_eval_reward']:.3f} | {large} | {'yes' if meets_target(s) else 'no'} |")
    lines += ["", "Candidates per run seed (status when not solved; rounds when it searched again):", ""]
    for task, runs in data["runs"].items():
        cells = [f"{seed}: {r['candidates']:,}" + ("" if r["status"] == "solved" else f" {r['status']}")
                 + (f" ({len(r['rounds'])} rounds)" if len(r.get("rounds") or ()) > 1 else "")
                 for seed, r in sorted(runs.items(), key=lambda kv: int(kv[0]))]
        lines.append(f"- {task}: " + "; ".join(cells))
    return lines


def label(data: dict) -> str:
    m = data["meta"]
    return m.get("label") or Path(m["json"]).stem.split("-")[-1]


def render(sources: list[dict], where: Path = ROOT / "results" / "seed-robustness") -> str:
    """The Markdown page (links relative to ``where``): the first results file's table
    first, then the others', then how each was made."""
    first, rest = sources[0], sources[1:]
    how = []
    for data in sources:
        m = data["meta"]
        link = os.path.relpath(ROOT / m["json"], where)
        runs = "; ".join(f"`{c}`" for c in m.get("commands") or [m["command"]])
        how.append(f"- {label(data)}: {runs} → [`{m['json']}`]({link}); task files "
                   f"`{m.get('tasks', 'tasks/karel')}`; {m['machine']}; {m['date']}." + (f" {m['note']}" if m.get("note") else ""))
    return "\n".join([
        "# Karel: candidates-to-solve over run seeds",
        "",
        "Generated by `benchmarks/seed_distribution.py`; do not edit by hand. "
        f"Full PBR, 10 run seeds per task ({label(first)}):",
        "",
        *table(first),
        "",
        *[line for data in rest for line in (f"## {label(data).capitalize()}", "", *table(data), "")],
        "## How it was made",
        "",
        "Each run is `pbrlang synth TASKS/TASK.toml --no-sketch --seed S --workers 1 --time-budget B` (B: the "
        "budget column), a fresh process, at run seeds 0..9. Median and 90th percentile: nearest rank over the "
        "run seeds, an unsolved run counted above every solved one. Solved: the program reaches the task's "
        "target on the evaluation seeds 0..999; a run whose first program passed only its training seeds and "
        "searched again with more validation worlds counts all its candidates (searched again). Target met: no "
        "unsolved run seed, and the 90th percentile within 3× the median or under 1 s. 100×100: the lowest mean "
        "reward of the runs' programs on 100×100 worlds (seeds: "
        + ", ".join(f"{t} {n}" for t, n in LARGE_SEEDS.items()) + "). Times are of a shared machine; the "
        "candidate counts do not depend on it, except where a run ends by its time budget.",
        "",
        *how,
        "",
        "The page again from the results: `python benchmarks/seed_distribution.py "
        + " ".join(f"--from {d['meta']['json']}" for d in sources) + " --page results/seed-robustness/distributions.md`.",
        "",
    ])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", default=",".join(TASKS[:-1]))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--budget", type=float, default=120.0, help="time budget per run, seconds")
    ap.add_argument("--label", default="before")
    ap.add_argument("--json", type=Path, help="results file (default results/seed-robustness/DATE-LABEL.json)")
    ap.add_argument("--page", type=Path, help="also write the Markdown page here")
    ap.add_argument("--from", dest="sources", type=Path, action="append",
                    help="only render the page from these results files (repeatable; the first is the headline)")
    ap.add_argument("--synth-arg", action="append", default=[], help="extra `pbrlang synth` argument (repeatable)")
    ap.add_argument("--task-dir", type=Path, default=ROOT / "tasks" / "karel", help="where TASK.toml are (a variant)")
    a = ap.parse_args(argv)
    where = (a.page or ROOT / "results" / "seed-robustness" / "x").resolve().parent
    if a.sources:
        text = render([json.loads(p.read_text()) for p in a.sources], where)
    else:
        date = datetime.date.today().isoformat()
        path = a.json or ROOT / "results" / "seed-robustness" / f"{date}-{a.label}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        data = json.loads(path.read_text()) if path.exists() else {"runs": {}}
        before = data.get("meta", {})
        command = "python benchmarks/seed_distribution.py " + " ".join(argv if argv is not None else sys.argv[1:])
        commands = before.get("commands") or ([before["command"]] if "command" in before else [])
        data["meta"] = {
            "json": str(path.resolve().relative_to(ROOT)), "label": a.label, "tasks": _shown(a.task_dir),
            "budget": a.budget, "seeds": list(range(a.seeds)), "date": date,
            "machine": f"{platform.node()} ({platform.machine()}, CPython {platform.python_version()}, "
                       f"{os.cpu_count()} cores, workers 1)",
            "commands": commands + [command] * (command not in commands),
        }
        for task in a.tasks.split(","):
            runs = data["runs"].setdefault(task, {})
            for seed in range(a.seeds):
                if str(seed) in runs:
                    continue
                r = synth(task, seed, a.budget, a.synth_arg, a.task_dir.resolve())
                r["large_reward"], r["large_seeds"] = large_reward(task, r["program"])
                r["budget_s"] = a.budget
                runs[str(seed)] = r
                print(f"{task:13s} seed {seed}: {r['status']:8s} {r['candidates']:>9,} candidates "
                      f"{r['search_time_s']:8.2f} s eval {r['eval_reward']:.3f}"
                      + (f" 100x100 {r['large_reward']:.3f}" if r["large_reward"] is not None else ""), flush=True)
                path.write_text(json.dumps(data, indent=1) + "\n")
        text = render([data], where)
    if a.page is not None:
        a.page.write_text(text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
