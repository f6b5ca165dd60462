"""``pbrlang bench karel``: regenerate the paper's Karel tables (§5.1, Appendices B, C).

Every cell is ``trials`` synthesis runs (run seeds 0..K-1, so different training
seeds), each evaluated on evaluation seeds 0..E-1, exactly as ``pbrlang synth``
does them.  Results go to ``<out>/karel.json`` after every run — a bench that is
stopped keeps what it finished, and running it again skips runs already there
with the same settings — and the tables to ``<out>/karel.md``.

Tables: 1 and 2 (mean reward and time of PBR against EnumS, EnumR,
PBR_Sket+EnumR and EnumS+PBR_Prog), 4 (PBR's programs at 100x100), 5 and 6
(Sket+EnumR and Sket+PBR_Prog with the ground-truth sketch, against PBR) and
7 (PBR's time for lambda in 0.02, 0.04, 0.1, 0.2 and cost only).
"""

from __future__ import annotations

import datetime
import json
import multiprocessing as mp
import platform
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pbrlang.domains.base import make
from pbrlang.fileio import write_atomic
from pbrlang.lang.parser import parse
from pbrlang.parallel import evaluator
from pbrlang.runtime.outcome import Budget
from pbrlang.synth import driver
from pbrlang.synth.task import load_task, with_overrides

ROOT = Path(__file__).resolve().parents[1]
KAREL_TASKS = ("stairclimber", "fourcorners", "topoff", "maze", "cleanhouse", "harvester", "doorkey")
LARGE_TASKS = ("stairclimber", "fourcorners", "topoff", "maze", "harvester")
"""Tasks with a size setting (Table 4 evaluates their PBR programs at 100x100)."""
LAMBDAS = ("0.02", "0.04", "0.1", "0.2", "cost")

PAPER_TIME = {  # Tables 2, 6 and 7 (seconds; None: >2hrs)
    "EnumS": (None, 1170.82, 1609.06, 3611.09, None, None),
    "EnumR": (None, 1187.31, 184.21, 2980.31, None, None),
    "PBR_Sket+EnumR": (None, 221.79, None, None, None, None),
    "EnumS+PBR_Prog": (20.13, 3.76, 3.10, 135.04, 890.12, 1262.79),
    "PBR": (22.02, 3.52, 2.85, 124.83, 537.67, 171.38),
    "Sket+EnumR": (142.15, 24.50, None, 3274.66, None, 685.35),
    "Sket+PBR_Prog": (6.10, 0.38, 0.44, 51.99, 31.13, 21.46),
}


@dataclass(frozen=True)
class Variant:
    """One row of a table: a method with its settings."""

    label: str
    method: str
    use_sketch: bool = False
    lam: str | None = None

    def key(self) -> str:
        return f"{self.method}|sketch={self.use_sketch}|lambda={self.lam}"


MAIN = (
    Variant("EnumS", "enums"),
    Variant("EnumR", "enumr", lam="0.1"),  # the paper tuned EnumR's lambda to 0.1
    Variant("PBR_Sket+EnumR", "sket+enumr"),
    Variant("EnumS+PBR_Prog", "enums+prog"),
    Variant("PBR", "pbr"),
)
ABLATION = (Variant("Sket+EnumR", "sket+enumr", use_sketch=True), Variant("Sket+PBR_Prog", "prog", use_sketch=True))
LAMBDA = tuple(Variant(f"lambda={v}" if v != "cost" else "cost only", "pbr", lam=v) for v in LAMBDAS)

TABLE_VARIANTS = {"1": MAIN, "2": MAIN, "4": (MAIN[-1],), "5": ABLATION + (MAIN[-1],), "6": ABLATION + (MAIN[-1],), "7": LAMBDA}


@dataclass
class BenchSettings:
    tables: tuple[str, ...]
    tasks: tuple[str, ...]
    methods: tuple[str, ...] | None
    trials: int
    eval_seeds: int
    budget: float
    workers: int
    out: Path


def _task(name: str, v: Variant, s: BenchSettings):
    t = load_task(ROOT / "tasks" / "karel" / f"{name}.toml")
    changes = {"time_budget_s": s.budget, "eval_seeds": s.eval_seeds}
    if v.lam == "cost":
        changes["cost_only"] = True
    elif v.lam is not None:
        changes["lam"] = float(v.lam)
    return with_overrides(t, **changes)


def _synthesize(name: str, v: Variant, s: BenchSettings, trial: int) -> dict:
    task = _task(name, v, s)
    domain = make(task.env, **task.env_args)
    return driver.synthesize(task, domain, task.sketch if v.use_sketch else None, trial,
                             method=v.method, workers=s.workers).record


def _isolated(fn, *args):
    """Run ``fn`` in a fresh child process, as ``pbrlang synth`` would run: a long-lived
    process grows a heap that slowed CleanHouse's search by a quarter."""
    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    with ProcessPoolExecutor(1, mp_context=ctx) as pool:
        return pool.submit(fn, *args).result()


def run_key(v: Variant, task: str, trial: int, s: BenchSettings) -> str:
    return f"{v.key()}|{task}|trial={trial}|budget={s.budget:g}|eval={s.eval_seeds}"


def bench_karel(s: BenchSettings, log: Callable[[str], None] = print) -> dict:
    """Run what the chosen tables need (skipping finished runs) and write JSON and Markdown."""
    s.out.mkdir(parents=True, exist_ok=True)
    json_path = s.out / "karel.json"
    data = _load(json_path, {"runs": {}, "large": {}})
    variants = list(dict.fromkeys(v for t in s.tables for v in TABLE_VARIANTS[t]))
    if s.methods:
        variants = [v for v in variants if v.method in s.methods]
    for v in variants:
        for name in s.tasks:
            if v.use_sketch and load_task(ROOT / "tasks" / "karel" / f"{name}.toml").sketch is None:
                continue  # the task file has no ground-truth sketch
            for trial in range(s.trials):
                key = run_key(v, name, trial, s)
                if key in data["runs"]:
                    continue
                t0 = time.perf_counter()
                r = _isolated(_synthesize, name, v, s, trial)
                data["runs"][key] = {k: r.get(k) for k in (
                    "task", "method", "method_label", "seed", "status", "search_time_s", "wall_time_s", "candidates",
                    "train_reward", "eval_reward", "eval_std", "sketch_found", "program", "lambda")}
                data["runs"][key]["variant"] = v.label
                log(f"{v.label:16s} {name:13s} trial {trial}: {r['status']:9s} eval {r['eval_reward']:.3f} "
                    f"in {r['search_time_s']:.2f} s ({r['candidates']:,} candidates; {time.perf_counter() - t0:.1f} s wall)")
                _save(data, json_path, s.workers)
    if "4" in s.tables:
        _large(data, s, log)
        _save(data, json_path, s.workers)
    md = render(data, s)
    write_atomic(s.out / "karel.md", md)
    return data


def _large(data: dict, s: BenchSettings, log) -> None:
    """Table 4: each PBR program evaluated at 100x100 (fewer seeds for slow tasks)."""
    seeds = {"maze": 200, "harvester": 50}
    for name in s.tasks:
        if name not in LARGE_TASKS:
            continue
        for trial in range(s.trials):
            key = run_key(MAIN[-1], name, trial, s)
            run = data["runs"].get(key)
            if run is None or key in data["large"]:
                continue
            domain = make(f"karel-{name}", size=100)
            n = min(seeds.get(name, s.eval_seeds), s.eval_seeds)
            ev = evaluator(s.workers).evaluate(parse(run["program"]), domain, range(n), Budget())
            data["large"][key] = {"task": name, "trial": trial, "seeds": n, "reward": ev.mean_reward}
            log(f"Table 4 {name:13s} trial {trial}: {ev.mean_reward:.3f} at 100x100 over {n} seeds")


def _load(path: Path, empty: dict) -> dict:
    """The results so far (a bench resumes from them), or ``empty``."""
    return json.loads(path.read_text()) if path.exists() else empty


def _save(data: dict, path: Path, workers: int) -> None:
    data["machine"] = f"{platform.node()} ({platform.machine()}, CPython {platform.python_version()}, workers {workers})"
    data["date"] = datetime.date.today().isoformat()
    write_atomic(path, json.dumps(data, indent=1) + "\n")


# ----- tables ------------------------------------------------------------------------------


def _cells(data: dict, v: Variant, name: str, s: BenchSettings) -> list[dict]:
    return [r for t in range(s.trials) if (r := data["runs"].get(run_key(v, name, t, s))) is not None]


def _mean_std(xs: list[float]) -> str:
    if not xs:
        return "-"
    if len(xs) == 1:
        return f"{xs[0]:.2f}"
    return f"{statistics.fmean(xs):.2f} ({statistics.pstdev(xs):.2f})"


def _time_cell(runs: list[dict], budget: float) -> str:
    if not runs:
        return "-"
    ok = [r for r in runs if r["eval_reward"] >= 1.0 - 1e-9]
    if not ok:
        return f">{budget:g}s"
    times = [r["search_time_s"] for r in runs]
    if len(times) == 1:
        return f"{times[0]:.2f}"
    cell = f"{statistics.fmean(times):.2f} ({statistics.pstdev(times):.2f}); median {statistics.median(times):.2f}"
    if len(ok) < len(runs):
        cell += f"; {len(ok)}/{len(runs)} at 1.0"
    return cell


def render(data: dict, s: BenchSettings) -> str:
    lines = [
        "# Karel benchmark (pbrlang bench karel)",
        "",
        f"Machine: {data.get('machine', '?')}. Date: {data.get('date', '?')}. Trials per cell: {s.trials} "
        f"(run seeds 0..{s.trials - 1}); evaluation over seeds 0..{s.eval_seeds - 1}; time budget {s.budget:g} s per run.",
        "Reward: the program's mean reward over the evaluation seeds; mean (std) over trials. "
        f"Time: search seconds; mean (std) and median over trials; >{s.budget:g}s: no trial reached 1.0.",
        "",
    ]
    tasks = list(s.tasks)
    head = "| method | " + " | ".join(tasks) + " |"
    rule = "|---|" + "---:|" * len(tasks)

    def table(title: str, variants, cell) -> None:
        lines.extend([f"## {title}", "", head, rule])
        for v in variants:
            if s.methods and v.method not in s.methods:
                continue
            lines.append(f"| {v.label} | " + " | ".join(cell(v, n) for n in tasks) + " |")
        lines.append("")

    reward = lambda v, n: _mean_std([r["eval_reward"] for r in _cells(data, v, n, s)])  # noqa: E731
    timing = lambda v, n: _time_cell(_cells(data, v, n, s), s.budget)  # noqa: E731
    if "1" in s.tables:
        table("Table 1: mean reward (std)", MAIN, reward)
    if "2" in s.tables:
        table("Table 2: time in seconds", MAIN, timing)
    if "4" in s.tables:
        lines.extend(["## Table 4: PBR's programs at 100x100", "", "| task | reward per trial |", "|---|---|"])
        for n in tasks:
            if n in LARGE_TASKS:
                vals = [data["large"].get(run_key(MAIN[-1], n, t, s)) for t in range(s.trials)]
                lines.append(f"| {n} | " + ", ".join(f"{x['reward']:.3f} ({x['seeds']} seeds)" for x in vals if x) + " |")
        lines.append("")
    if "5" in s.tables:
        table("Table 5: mean reward (std), ground-truth sketch given", ABLATION + (MAIN[-1],), reward)
    if "6" in s.tables:
        table("Table 6: time in seconds, ground-truth sketch given", ABLATION + (MAIN[-1],), timing)
    if "7" in s.tables:
        table("Table 7: PBR's time in seconds by lambda", LAMBDA, timing)
    paper = ["## Paper times (seconds; >2h: not found)", "", "| method | " + " | ".join(KAREL_TASKS[:6]) + " |",
             "|---|" + "---:|" * 6]
    for label, ts in PAPER_TIME.items():
        paper.append(f"| {label} | " + " | ".join(">2h" if x is None else f"{x:g}" for x in ts) + " |")
    lines.extend(paper + [""])
    return "\n".join(lines)
